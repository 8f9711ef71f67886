#pragma once
// Image files of a layout: listing a folder of them, and pairing them with a timestamps file.
#include <filesystem>
#include <string>
#include <vector>

#include "capture/replay/image_sequence_source.hpp"

namespace kuupvo::capture::replay {

/// The file's extension in lower case, with its dot (".png"); empty when it has none.
std::string lowercase_extension(const std::filesystem::path& file);

/// True for the extensions OpenCV reads as still images (png, jpg, jpeg, pgm, ppm, pnm, bmp, tif, tiff), any case.
bool is_image_file(const std::filesystem::path& file);

/// True when `folder` directly holds at least one image file.
bool has_image_files(const std::filesystem::path& folder);

/// Name order with the numbers in names compared by value: img_2 before img_10, 000123 as 123.
bool natural_less(const std::string& a, const std::string& b);

/// The image files directly in `folder`, in natural_less order of their names; an error when the folder is missing
/// or holds none.
Result<std::vector<std::string>> list_image_files(const std::filesystem::path& folder);

/// The images of `folder` in natural_less order, timed by field `time_field` of `times_file` (seconds), line by line; an
/// error when the counts differ.
Result<std::vector<SequenceImage>> timed_images(const std::filesystem::path& folder,
                                                const std::filesystem::path& times_file, std::size_t time_field);

}  // namespace kuupvo::capture::replay
