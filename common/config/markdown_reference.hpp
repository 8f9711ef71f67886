#pragma once
// The config reference in Markdown, rendered from describe() (see schema.hpp): config/README.md's key tables.
//
//     auto text = config::markdown_reference(daemon::KuupvodConfig{});
//
// Every section whose Doc has a text gets a heading (its full path; "##" at the top level, one more "#" per level
// below), that text as its paragraph, and a table of its keys: key | type, range, unit | default | meaning. A
// section without a text is part of its parent's table, its keys under their full paths. The range is the field's
// Range{}, a rule of v.check() follows it in the same cell, the default is the value visited (the member
// initialisers), and a default chosen on one data set says so (Doc::tuned_on). A field or a choice without a text
// is an error: the reference has no key without a meaning.
#include <string>
#include <string_view>
#include <vector>

#include "common/config/schema.hpp"
#include "common/result.hpp"

namespace kuupvo::config {

class MarkdownReference {
public:
    MarkdownReference();

    void field(std::string_view key, bool& value, const Doc& doc = {});
    void field(std::string_view key, std::string& value, const Doc& doc = {});
    void field(std::string_view key, std::vector<double>& value, const Doc& doc = {});
    void field(std::string_view key, std::vector<std::string>& value, const Doc& doc = {});
    void field(std::string_view key, int& value, Range<int> range, const Doc& doc = {});
    void field(std::string_view key, double& value, Range<double> range, const Doc& doc = {});

    template <class E, class Table>
    void choice(std::string_view key, E& value, const Table& table, const Doc& doc = {}) {
        std::string names;
        for (const auto& entry : table) names += (names.empty() ? "`" : ", `") + std::string(entry.name) + "`";
        add(key, names, "`" + std::string(name_of(value, table)) + "`", doc);
    }

    template <class S>
    void section(std::string_view key, S& sub, const Doc& doc = {}) {
        const Place outer = enter(key, doc);
        describe(*this, sub);
        place_ = outer;
    }

    /// The rule is shown with the key it names, after its range; an empty message (the rule holds for the value
    /// visited and says nothing then) is left out.
    void check(bool ok, std::string_view key, const std::string& message);

    /// The headings, paragraphs and tables, or the keys that lack a meaning.
    Result<std::string> markdown() const;

private:
    struct Row {
        std::string key;  ///< full path
        std::string type;
        std::string default_value;
        std::string meaning;
    };
    struct Block {
        std::string path;  ///< empty for the root
        int depth = 0;     ///< 0 for the root, 1 for a top-level section
        std::string text;
        std::vector<Row> rows;
    };
    /// Where the visit is: the block rows go to, and the path and depth of the section being visited.
    struct Place {
        std::size_t block = 0;
        std::string path;
        int depth = 0;
    };
    struct Rule {
        std::string key;  ///< full path
        std::string message;
    };

    Place enter(std::string_view key, const Doc& doc);
    void add(std::string_view key, std::string type, std::string default_value, const Doc& doc);
    std::string path_of(std::string_view key) const;

    std::vector<Block> blocks_;
    Place place_;
    std::vector<Rule> rules_;
    std::vector<std::string> errors_;
};

/// The Markdown reference of a described config, at the values of `config` (its defaults, for a default-constructed
/// one).
template <class S>
Result<std::string> markdown_reference(const S& config) {
    S copy = config;  // describe() takes a mutable reference, as the reader needs one
    MarkdownReference reference;
    describe(reference, copy);
    return reference.markdown();
}

}  // namespace kuupvo::config
