#pragma once
// How a config struct is described once, for reading, writing and documenting alike.
//
// Each config struct has, beside it, a function template
//     template <class V> void describe(V& v, MyConfig& c) {
//         v.field("n_features", c.n_features, config::Range<int>{1, 100000},
//                 config::Doc("most features kept per frame"));
//         v.field("window_px", c.window_px, config::Range<double>{1, 1000}, config::Doc("search radius").unit("px"));
//         v.choice("matcher", c.matcher, kMatcherNames, config::Doc("how descriptors are matched"));
//         v.section("grid", c.grid, config::Doc("The paragraph above the grid's table."));
//         v.check(c.min < c.max, "min", "must be smaller than max");
//     }
// A visitor (config::JsonReader, config::JsonWriter, config::MarkdownReference) walks it. The struct's member
// initialisers are the defaults; Range{} is what the reader accepts; Doc is what config/README.md says of the key
// (the reader and the writer ignore it), so that each key's range, default and meaning are stated once.
#include <string_view>
#include <utility>

namespace kuupvo::config {

/// What the config reference says of a key or a block (common/config/markdown_reference.hpp renders it).
///  - a field's or a choice's text is its meaning, a phrase as a table cell shows it (no final full stop);
///  - a section's text is the paragraph under its own heading, above its table; a section without one is part of its
///    parent's table.
class Doc {
public:
    constexpr Doc() = default;
    constexpr explicit Doc(std::string_view text) : text_(text) {}

    /// The unit of a number, written after its range: "px", "deg", "m", "s", "ms", "Hz".
    constexpr Doc unit(std::string_view unit) const {
        Doc doc = *this;
        doc.unit_ = unit;
        return doc;
    }
    /// The default was chosen on this data alone (e.g. "kitti-mini-straight"), so it may not suit another camera
    /// or scene; the reference flags it beside the default.
    constexpr Doc tuned_on(std::string_view data) const {
        Doc doc = *this;
        doc.tuned_on_ = data;
        return doc;
    }

    constexpr std::string_view text() const { return text_; }
    constexpr std::string_view unit() const { return unit_; }
    constexpr std::string_view tuned_on() const { return tuned_on_; }

private:
    std::string_view text_;
    std::string_view unit_;
    std::string_view tuned_on_;
};

/// Inclusive bounds of a numeric field.
template <class T>
struct Range {
    T min;
    T max;
};

/// A table from config names to enum values; the first name of a value is the one written out.
template <class E>
struct Name {
    std::string_view name;
    E value;
};

template <class E, class Table>
std::string_view name_of(E value, const Table& table) {
    for (const auto& entry : table)
        if (entry.value == value) return entry.name;
    return "?";
}

template <class E, class Table>
bool value_of(std::string_view name, const Table& table, E& out) {
    for (const auto& entry : table) {
        if (entry.name == name) {
            out = entry.value;
            return true;
        }
    }
    return false;
}

}  // namespace kuupvo::config
