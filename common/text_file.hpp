#pragma once
// Reading and writing a whole text file at once, with the error naming the file.
#include <string>

#include "common/result.hpp"

namespace kuupvo {

/// The whole of `file`, as it is (no newline conversion).
Result<std::string> read_text_file(const std::string& file);

/// Writes `text` to `file` as it is (no newline conversion), replacing what was there.
Status write_text_file(const std::string& file, const std::string& text);

/// Whether write_text_file(file, ...) can succeed: the file is writable, or it does not exist and its folder is.
/// Checked before a long run whose result goes there, so a mistyped path fails at once instead of at the end.
Status check_writable(const std::string& file);

/// The same for a tool's output folder: it is a folder that can be written, or it does not exist yet and the nearest
/// folder above it that exists can be written (the tool creates the rest).
Status check_writable_folder(const std::string& folder);

}  // namespace kuupvo
