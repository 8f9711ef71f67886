#pragma once
// Writing a whole text file at once, with the error naming the file.
#include <string>

#include "common/result.hpp"

namespace kuupvo {

/// Writes `text` to `file` as it is (no newline conversion), replacing what was there.
Status write_text_file(const std::string& file, const std::string& text);

}  // namespace kuupvo
