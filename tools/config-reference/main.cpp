// kuupvo-config-reference: writes config/README.md from its template and the descriptions in describe() (see
// tools/config-reference/config_reference.hpp). `make config-reference` runs it.
#include <iostream>
#include <string>

#include "common/command_line_tool.hpp"
#include "common/text_file.hpp"
#include "tools/config-reference/config_reference.hpp"

namespace {
constexpr const char* kUsage =
    "usage: kuupvo-config-reference TEMPLATE OUTPUT\n"
    "  writes OUTPUT (config/README.md) from TEMPLATE (config/README.md.in), whose line @KEY_TABLES@ becomes the\n"
    "  tables of kuupvod's config keys, rendered from the describe() functions\n";

int fail(const std::string& message) { return kuupvo::fail("kuupvo-config-reference", message); }
}  // namespace

int main(int argc, char** argv) {
    if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
        std::cout << kUsage;
        return 0;
    }
    if (argc != 3) return fail(std::string("expected TEMPLATE and OUTPUT\n") + kUsage);
    auto template_text = kuupvo::read_text_file(argv[1]);
    if (!template_text) return fail(template_text.message());
    auto readme = kuupvo::config_reference::render_readme(*template_text);
    if (!readme) return fail(std::string(argv[1]) + ": " + readme.message());
    if (auto written = kuupvo::write_text_file(argv[2], *readme); !written) return fail(written.message());
    return 0;
}
