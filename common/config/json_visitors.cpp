#include "common/config/json_visitors.hpp"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "common/text_file.hpp"

namespace kuupvo::config {
namespace detail {

std::string join_path(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string type_name(const nlohmann::json& j) {
    if (j.is_number_integer()) return "an integer";
    if (j.is_number_float()) return "a number";
    if (j.is_boolean()) return "a boolean";
    if (j.is_string()) return "a string";
    if (j.is_array()) return "an array";
    if (j.is_object()) return "an object";
    return "null";
}

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}
}  // namespace

std::string closest_key(std::string_view unknown, const std::set<std::string>& known) {
    std::string best;
    std::size_t best_distance = 3;  // suggest only near misses: a typo, not a different word
    for (const auto& k : known) {
        const std::size_t d = edit_distance(unknown, k);
        if (d < best_distance) {
            best_distance = d;
            best = k;
        }
    }
    return best;
}

}  // namespace detail

JsonReader::JsonReader(const nlohmann::json& node, std::string path, std::vector<std::string>& errors,
                       std::span<const MovedKey> moved)
    : node_(node), path_(std::move(path)), errors_(errors), moved_(moved) {}

const nlohmann::json* JsonReader::take(std::string_view key) {
    known_.insert(std::string(key));
    const auto it = node_.find(std::string(key));
    return it == node_.end() ? nullptr : &*it;
}

void JsonReader::error(std::string_view key, const std::string& message) {
    errors_.push_back(detail::join_path(path_, key) + ": " + message);
}

void JsonReader::wrong_type(std::string_view key, const nlohmann::json& j, const char* expected) {
    error(key, std::string("expected ") + expected + ", got " + detail::type_name(j) + " (" + j.dump() + ")");
}

void JsonReader::field(std::string_view key, bool& value, const Doc&) {
    const nlohmann::json* j = take(key);
    if (!j) return;
    if (!j->is_boolean()) return wrong_type(key, *j, "true or false");
    value = j->get<bool>();
}

void JsonReader::field(std::string_view key, std::string& value, const Doc&) {
    const nlohmann::json* j = take(key);
    if (!j) return;
    if (!j->is_string()) return wrong_type(key, *j, "a string");
    value = j->get<std::string>();
}

void JsonReader::field(std::string_view key, std::vector<double>& value, const Doc&) {
    const nlohmann::json* j = take(key);
    if (!j) return;
    if (!j->is_array()) return wrong_type(key, *j, "an array of numbers");
    std::vector<double> out;
    for (const auto& e : *j) {
        if (!e.is_number()) return wrong_type(key, *j, "an array of numbers");
        out.push_back(e.get<double>());
    }
    value = std::move(out);
}

void JsonReader::field(std::string_view key, std::vector<std::string>& value, const Doc&) {
    const nlohmann::json* j = take(key);
    if (!j) return;
    if (!j->is_array()) return wrong_type(key, *j, "an array of strings");
    std::vector<std::string> out;
    for (const auto& e : *j) {
        if (!e.is_string()) return wrong_type(key, *j, "an array of strings");
        out.push_back(e.get<std::string>());
    }
    value = std::move(out);
}

void JsonReader::field(std::string_view key, int& value, Range<int> range, const Doc&) {
    const nlohmann::json* j = take(key);
    if (!j) return;
    // 3.0 is accepted as an integer; 3.5 is not.
    const bool integral = j->is_number_integer() || (j->is_number_float() && std::isfinite(j->get<double>()) &&
                                                     j->get<double>() == std::floor(j->get<double>()));
    if (!integral) return wrong_type(key, *j, "an integer");
    const double v = j->get<double>();
    if (v < range.min || v > range.max) {
        return error(key,
                     j->dump() + " is not in [" + std::to_string(range.min) + ", " + std::to_string(range.max) + "]");
    }
    value = static_cast<int>(v);
}

void JsonReader::field(std::string_view key, double& value, Range<double> range, const Doc&) {
    const nlohmann::json* j = take(key);
    if (!j) return;
    if (!j->is_number()) return wrong_type(key, *j, "a number");
    const double v = j->get<double>();
    if (!(v >= range.min && v <= range.max)) {
        return error(key, j->dump() + " is not in [" + detail::format_number(range.min) + ", " +
                              detail::format_number(range.max) + "]");
    }
    value = v;
}

void JsonReader::finish() {
    for (const auto& [key, _] : node_.items()) {
        if (known_.count(key)) continue;
        const std::string path = detail::join_path(path_, key);
        const auto moved =
            std::find_if(moved_.begin(), moved_.end(), [&](const MovedKey& m) { return m.from == path; });
        if (moved != moved_.end()) {
            errors_.push_back(path + ": this key moved to " + std::string(moved->to));
            continue;
        }
        std::string message = "unknown key";
        const std::string suggestion = detail::closest_key(key, known_);
        if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
        if (!known_.empty()) {
            std::string all;
            for (const auto& k : known_) all += (all.empty() ? "" : ", ") + k;
            message += "; known keys here: " + all;
        }
        errors_.push_back(path + ": " + message);
    }
}

namespace {
/// "origin:line:column" of byte `at` of `text`, as an editor shows it.
std::string position_in(const std::string& text, std::size_t at, const std::string& origin) {
    at = std::min(at, text.size());
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + at, '\n'));
    const std::size_t line_start = text.rfind('\n', at == 0 ? 0 : at - 1);
    const std::size_t column = at - (line_start == std::string::npos || at == 0 ? 0 : line_start + 1) + 1;
    return origin + ":" + std::to_string(line) + ":" + std::to_string(column);
}

/// One pass over `text`, outside strings and in them: where it first nests arrays and objects deeper than a limit
/// (the scan stops there), the byte offsets of its keys in document order (the string before each ':' outside
/// strings), and of its first escaped NUL (\u0000) in a string.
struct TextScan {
    std::optional<std::size_t> too_deep;
    std::vector<std::size_t> keys;
    std::optional<std::size_t> nul;
};

TextScan scan_text(const std::string& text, int max_depth) {
    TextScan scan;
    int depth = 0;
    std::size_t last_string_start = std::string::npos;  // of a string that may be a key, while it may be
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (escaped) {
                escaped = false;
                if (c == 'u' && !scan.nul && text.compare(i + 1, 4, "0000") == 0) scan.nul = i - 1;
            } else if (c == '\\') {
                escaped = true;
            } else if (c == '"') {
                in_string = false;
            }
            continue;
        }
        if (c == '"') {
            in_string = true;
            last_string_start = i;
            continue;
        }
        if (c == ':' && last_string_start != std::string::npos) {
            scan.keys.push_back(last_string_start);
        } else if (c == '{' || c == '[') {
            if (++depth > max_depth) {
                scan.too_deep = i;
                return scan;
            }
        } else if (c == '}' || c == ']') {
            --depth;
        }
        if (c != ' ' && c != '\t' && c != '\n' && c != '\r') last_string_start = std::string::npos;
    }
    return scan;
}

/// What the parser's callback found that JSON allows but a config must not hold.
struct Refusals {
    std::vector<std::vector<std::string>> keys_seen;  // one set per open object, innermost last
    std::size_t key_events = 0;
    std::optional<std::size_t> duplicate_key;  // index of the key event, in document order
    std::string duplicate_name;
    bool nul = false;
};
}  // namespace

Result<nlohmann::json> parse_text(const std::string& text, const std::string& origin) {
    // kuupvo's configs nest a few levels deep. A document nested thousands deep is a damaged or hostile file, and
    // nlohmann's destructor and dump() recurse once per level: it is refused before it is parsed.
    const TextScan scan = scan_text(text, kMaxJsonNesting);
    if (const auto at = scan.too_deep) {
        return make_error(position_in(text, *at, origin) + ": not valid JSON: nested deeper than " +
                          std::to_string(kMaxJsonNesting) + " levels");
    }
    // Duplicate keys and NUL characters are valid JSON: nlohmann keeps the last of two keys silently, and a NUL
    // cuts a path or a name short where it is handed to the system.
    Refusals refusals;
    const nlohmann::json::parser_callback_t check = [&refusals](int, nlohmann::json::parse_event_t event,
                                                                nlohmann::json& parsed) {
        using Event = nlohmann::json::parse_event_t;
        if (event == Event::object_start) refusals.keys_seen.emplace_back();
        if (event == Event::object_end && !refusals.keys_seen.empty()) refusals.keys_seen.pop_back();
        if (event == Event::key && !refusals.keys_seen.empty()) {
            const std::string& key = parsed.get_ref<const std::string&>();
            std::vector<std::string>& seen = refusals.keys_seen.back();
            if (!refusals.duplicate_key && std::find(seen.begin(), seen.end(), key) != seen.end()) {
                refusals.duplicate_key = refusals.key_events;
                refusals.duplicate_name = key;
            }
            seen.push_back(key);
            ++refusals.key_events;
        }
        if ((event == Event::key || event == Event::value) && parsed.is_string() &&
            parsed.get_ref<const std::string&>().find('\0') != std::string::npos)
            refusals.nul = true;
        return true;
    };
    try {
        nlohmann::json parsed = nlohmann::json::parse(text, check);
        if (refusals.duplicate_key || refusals.nul) {
            if (refusals.duplicate_key) {
                const std::size_t at =
                    *refusals.duplicate_key < scan.keys.size() ? scan.keys[*refusals.duplicate_key] : 0;
                return make_error(position_in(text, at, origin) + ": the key \"" + refusals.duplicate_name +
                                  "\" appears twice in the same object (JSON readers differ on which one wins)");
            }
            return make_error(position_in(text, scan.nul.value_or(0), origin) +
                              ": a string holds a NUL character (\\u0000)");
        }
        return parsed;
    } catch (const nlohmann::json::parse_error& e) {
        return make_error(position_in(text, e.byte == 0 ? 0 : e.byte - 1, origin) + ": not valid JSON: " + e.what());
    } catch (const nlohmann::json::exception& e) {
        // A number that overflows a double (1e400) is out_of_range, and it carries no position.
        return make_error(origin + ": not valid JSON: " + e.what());
    }
}

Result<nlohmann::json> parse_file(const std::string& file) {
    auto text = read_text_file(file);
    if (!text) return text.error();
    return parse_text(*text, file);
}

}  // namespace kuupvo::config
