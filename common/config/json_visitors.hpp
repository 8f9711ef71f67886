#pragma once
// The strict JSON reader and the writer for config structs described with describe() (see schema.hpp).
//
// Reading is strict: an unknown key, a wrong type, an out-of-range number or an unknown enum name is an error
// naming the full path, e.g. "vo.features.orb.n_features: -5 is not in [1, 100000]". A missing key keeps the
// struct's default. All errors of a document are collected, so one run shows every mistake. A key that moved
// (a MovedKey table handed to read()) is refused like any unknown key, with a message naming where it went.
#include <cmath>
#include <limits>
#include <set>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/schema.hpp"
#include "common/result.hpp"

namespace kuupvo::config {

namespace detail {
std::string join_path(const std::string& path, std::string_view key);
std::string type_name(const nlohmann::json& j);
std::string closest_key(std::string_view unknown, const std::set<std::string>& known);
template <class T>
std::string format_number(T v) {
    nlohmann::json j = v;
    return j.dump();
}
}  // namespace detail

/// A key that moved: reading a document that still has `from` fails with "from: this key moved to to". Both are
/// full paths ("vo.tracking.keyframe_below_inliers").
struct MovedKey {
    std::string_view from;
    std::string_view to;
};

class JsonReader {
public:
    JsonReader(const nlohmann::json& node, std::string path, std::vector<std::string>& errors,
               std::span<const MovedKey> moved = {});

    void field(std::string_view key, bool& value, const Doc& = {});
    void field(std::string_view key, std::string& value, const Doc& = {});
    void field(std::string_view key, std::vector<double>& value, const Doc& = {});
    void field(std::string_view key, std::vector<std::string>& value, const Doc& = {});
    void field(std::string_view key, int& value, Range<int> range, const Doc& = {});
    void field(std::string_view key, double& value, Range<double> range, const Doc& = {});

    template <class E, class Table>
    void choice(std::string_view key, E& value, const Table& table, const Doc& = {}) {
        const nlohmann::json* j = take(key);
        if (!j) return;
        if (!j->is_string()) {
            wrong_type(key, *j, "a string");
            return;
        }
        const std::string name = j->get<std::string>();
        if (value_of(name, table, value)) return;
        std::string expected;
        for (const auto& entry : table) expected += (expected.empty() ? "" : ", ") + std::string(entry.name);
        error(key, "'" + name + "' is not one of: " + expected);
    }

    template <class S>
    void section(std::string_view key, S& sub, const Doc& = {}) {
        const nlohmann::json* j = take(key);
        if (!j) return;
        if (!j->is_object()) {
            wrong_type(key, *j, "an object");
            return;
        }
        JsonReader reader(*j, detail::join_path(path_, key), errors_, moved_);
        describe(reader, sub);
        reader.finish();
    }

    /// A rule across fields; checked after the fields it names were read.
    void check(bool ok, std::string_view key, const std::string& message) {
        if (!ok) error(key, message);
    }

    /// Reports the keys that no field asked for, naming the new place of one that moved. Called once after
    /// describe().
    void finish();

private:
    const nlohmann::json* take(std::string_view key);
    void error(std::string_view key, const std::string& message);
    void wrong_type(std::string_view key, const nlohmann::json& j, const char* expected);

    const nlohmann::json& node_;
    std::string path_;
    std::vector<std::string>& errors_;
    std::span<const MovedKey> moved_;
    std::set<std::string> known_;
};

/// Writes in describe() order (ordered_json), so printed configs read like config/default.json.
class JsonWriter {
public:
    explicit JsonWriter(nlohmann::ordered_json& out) : out_(out) { out_ = nlohmann::json::object(); }

    template <class T>
    void field(std::string_view key, const T& value, const Doc& = {}) {
        out_[std::string(key)] = value;
    }
    template <class T, class R>
    void field(std::string_view key, const T& value, Range<R>, const Doc& = {}) {
        out_[std::string(key)] = value;
    }
    template <class E, class Table>
    void choice(std::string_view key, const E& value, const Table& table, const Doc& = {}) {
        out_[std::string(key)] = std::string(name_of(value, table));
    }
    template <class S>
    void section(std::string_view key, S& sub, const Doc& = {}) {
        JsonWriter writer(out_[std::string(key)]);
        describe(writer, sub);
    }
    void check(bool, std::string_view, const std::string&) {}

private:
    nlohmann::ordered_json& out_;
};

/// Reads `node` on top of `defaults`; the error lists every problem, one per line. `moved` lists the keys that
/// moved, by their full paths under `root_path`.
template <class S>
Result<S> read(const nlohmann::json& node, S defaults, const std::string& root_path = "",
               std::span<const MovedKey> moved = {}) {
    std::vector<std::string> errors;
    if (!node.is_object()) {
        return make_error((root_path.empty() ? std::string("config") : root_path) + ": expected an object, got " +
                          detail::type_name(node));
    }
    JsonReader reader(node, root_path, errors, moved);
    describe(reader, defaults);
    reader.finish();
    if (errors.empty()) return defaults;
    std::string message;
    for (const auto& e : errors) message += (message.empty() ? "" : "\n") + e;
    return make_error(message);
}

template <class S>
nlohmann::ordered_json write(const S& value) {
    nlohmann::ordered_json out;
    S copy = value;  // describe() takes a mutable reference, as the reader needs one
    JsonWriter writer(out);
    describe(writer, copy);
    return out;
}

/// Arrays and objects nested deeper than this are refused by parse_text().
inline constexpr int kMaxJsonNesting = 64;

/// Parses JSON text; the error names `origin` (a file name) and the line and column of a syntax error.
Result<nlohmann::json> parse_text(const std::string& text, const std::string& origin);
/// Reads and parses a JSON file.
Result<nlohmann::json> parse_file(const std::string& file);

}  // namespace kuupvo::config
