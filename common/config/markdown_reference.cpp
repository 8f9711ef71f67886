#include "common/config/markdown_reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace kuupvo::config {
namespace {

constexpr std::size_t kLineWidth = 120;

/// The shortest text that reads back as `v`, as a person writes it: 640, 0.001, 1e6, 1e-8.
std::string number(double v) {
    if (v == std::floor(v) && std::fabs(v) < 1e5) return std::to_string(static_cast<long long>(v));
    std::string text;
    for (int precision = 1; precision <= 17; ++precision) {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%.*g", precision, v);
        text = buffer;
        if (std::strtod(buffer, nullptr) == v) break;
    }
    const std::size_t e = text.find('e');
    if (e == std::string::npos) return text;
    // printf's exponent has a sign and two digits at least: 1e+06 -> 1e6, 1e-08 -> 1e-8.
    const bool negative = text[e + 1] == '-';
    const std::size_t digits = text.find_first_not_of("+-0", e + 1);
    return text.substr(0, e) + (negative ? "e-" : "e") + text.substr(digits);
}

std::string range_text(const char* kind, const std::string& min, const std::string& max) {
    return std::string(kind) + ", [" + min + ", " + max + "]";
}

std::string cell(const std::string& text) {
    std::string out;
    for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
}

/// A word that would start a list, a heading, a quote or a table when it opened a line of a paragraph.
bool opens_block(const std::string& word) {
    if (word == "-" || word == "+" || word == "*" || word[0] == '#' || word[0] == '>' || word[0] == '|') return true;
    const std::size_t digits = word.find_first_not_of("0123456789");
    return digits > 0 && digits != std::string::npos && (word[digits] == '.' || word[digits] == ')');
}

/// `text` wrapped at kLineWidth, never inside a code span or before a word that would open a block (a line may run
/// longer then); a blank line ("\n\n") in it separates paragraphs.
std::string wrap(std::string_view text) {
    std::string out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t end = std::min(text.find("\n\n", start), text.size());
        std::string line;
        std::size_t i = start;
        while (i < end) {
            const std::size_t space = std::min(text.find_first_of(" \n", i), end);
            const std::string word(text.substr(i, space - i));
            i = space + 1;
            if (word.empty()) continue;
            const bool in_code_span = std::count(line.begin(), line.end(), '`') % 2 == 1;
            if (!line.empty() && line.size() + 1 + word.size() > kLineWidth && !in_code_span && !opens_block(word)) {
                out += line + "\n";
                line.clear();
            }
            line += (line.empty() ? "" : " ") + word;
        }
        out += line;
        start = end + 2;
        if (start <= text.size()) out += "\n\n";
    }
    return out;
}

}  // namespace

MarkdownReference::MarkdownReference() : blocks_(1) {}

std::string MarkdownReference::path_of(std::string_view key) const {
    return place_.path.empty() ? std::string(key) : place_.path + "." + std::string(key);
}

MarkdownReference::Place MarkdownReference::enter(std::string_view key, const Doc& doc) {
    const Place outer = place_;
    place_.path = path_of(key);
    place_.depth = outer.depth + 1;
    if (!doc.text().empty()) {
        blocks_.push_back(Block{place_.path, place_.depth, std::string(doc.text()), {}});
        place_.block = blocks_.size() - 1;
    }
    return outer;
}

void MarkdownReference::add(std::string_view key, std::string type, std::string default_value, const Doc& doc) {
    const std::string path = path_of(key);
    if (doc.text().empty()) errors_.push_back(path + ": no meaning (the config::Doc of its describe() call)");
    if (!doc.unit().empty()) type += " " + std::string(doc.unit());
    if (!doc.tuned_on().empty()) default_value += " (tuned on: " + std::string(doc.tuned_on()) + ")";
    blocks_[place_.block].rows.push_back(Row{path, std::move(type), std::move(default_value), std::string(doc.text())});
}

void MarkdownReference::field(std::string_view key, bool& value, const Doc& doc) {
    add(key, "boolean", value ? "`true`" : "`false`", doc);
}

void MarkdownReference::field(std::string_view key, std::string& value, const Doc& doc) {
    add(key, "string", value.empty() ? "empty" : "`" + value + "`", doc);
}

void MarkdownReference::field(std::string_view key, std::vector<double>& value, const Doc& doc) {
    std::string items;
    for (const double v : value) items += (items.empty() ? "" : ", ") + number(v);
    add(key, "array of numbers", "`[" + items + "]`", doc);
}

void MarkdownReference::field(std::string_view key, std::vector<std::string>& value, const Doc& doc) {
    std::string items;
    for (const auto& v : value) items += (items.empty() ? "\"" : ", \"") + v + "\"";
    add(key, "array of strings", "`[" + items + "]`", doc);
}

void MarkdownReference::field(std::string_view key, int& value, Range<int> range, const Doc& doc) {
    add(key, range_text("integer", std::to_string(range.min), std::to_string(range.max)), std::to_string(value), doc);
}

void MarkdownReference::field(std::string_view key, double& value, Range<double> range, const Doc& doc) {
    add(key, range_text("number", number(range.min), number(range.max)), number(value), doc);
}

void MarkdownReference::check(bool, std::string_view key, const std::string& message) {
    if (!message.empty()) rules_.push_back(Rule{path_of(key), message});
}

Result<std::string> MarkdownReference::markdown() const {
    std::vector<std::string> errors = errors_;
    std::vector<Block> blocks = blocks_;
    for (const Rule& rule : rules_) {
        bool found = false;
        for (Block& block : blocks) {
            for (Row& row : block.rows) {
                if (row.key != rule.key) continue;
                row.type += "; " + rule.message;
                found = true;
            }
        }
        if (!found) errors.push_back(rule.key + ": a v.check() names this key, which has no field");
    }
    if (!errors.empty()) {
        std::string message;
        for (const auto& e : errors) message += (message.empty() ? "" : "\n") + e;
        return make_error(message);
    }

    std::vector<std::string> parts;
    for (const Block& block : blocks) {
        if (block.depth > 0)
            parts.push_back(std::string(static_cast<std::size_t>(block.depth) + 1, '#') + " `" + block.path + "`");
        if (!block.text.empty()) parts.push_back(wrap(block.text));
        if (block.rows.empty()) continue;
        std::string table = "| key | type, range, unit | default | meaning |\n|---|---|---|---|";
        for (const Row& row : block.rows) {
            table += "\n| `" + row.key + "` | " + cell(row.type) + " | " + cell(row.default_value) + " | " +
                     cell(row.meaning) + " |";
        }
        parts.push_back(table);
    }
    std::string out;
    for (const auto& part : parts) out += (out.empty() ? "" : "\n\n") + part;
    return out + "\n";
}

}  // namespace kuupvo::config
