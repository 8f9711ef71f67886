#pragma once
// config/README.md from its template, config/README.md.in, and the descriptions in kuupvod's describe() functions:
// the template's line "@KEY_TABLES@" becomes the key tables (common/config/markdown_reference.hpp), and the rest of
// the template, the hand-written introduction and notes, is kept as it is. `make config-reference` writes it; a test
// checks that the committed file is what this gives.
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace kuupvo::config_reference {

/// The line of the template that the key tables replace.
inline constexpr std::string_view kMarker = "@KEY_TABLES@";

/// The whole of config/README.md for `template_text`; an error when the marker is not on a line of its own exactly
/// once, or when a key lacks its meaning.
Result<std::string> render_readme(std::string_view template_text);

}  // namespace kuupvo::config_reference
