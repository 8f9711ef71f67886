#include "capture/replay/image_files.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>
#include <system_error>

#include "capture/replay/text_lines.hpp"

namespace fs = std::filesystem;

namespace kuupvo::capture::replay {

std::string lowercase_extension(const fs::path& file) {
    std::string extension = file.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return extension;
}

bool is_image_file(const fs::path& file) {
    static constexpr std::array<std::string_view, 9> kExtensions{".png", ".jpg", ".jpeg", ".pgm", ".ppm",
                                                                 ".pnm", ".bmp", ".tif",  ".tiff"};
    const std::string extension = lowercase_extension(file);
    return std::find(kExtensions.begin(), kExtensions.end(), extension) != kExtensions.end();
}

bool natural_less(const std::string& a, const std::string& b) {
    const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (is_digit(a[i]) && is_digit(b[j])) {
            // Numbers of any length compare by value: without their leading zeros, the shorter one is smaller.
            std::size_t i_end = i, j_end = j;
            while (i_end < a.size() && is_digit(a[i_end])) ++i_end;
            while (j_end < b.size() && is_digit(b[j_end])) ++j_end;
            std::size_t i_first = i, j_first = j;
            while (i_first + 1 < i_end && a[i_first] == '0') ++i_first;
            while (j_first + 1 < j_end && b[j_first] == '0') ++j_first;
            const std::string_view x(a.data() + i_first, i_end - i_first), y(b.data() + j_first, j_end - j_first);
            if (x.size() != y.size()) return x.size() < y.size();
            if (x != y) return x < y;
            i = i_end;
            j = j_end;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
    return a < b;  // equal as numbers ("img_01", "img_1"): any fixed order
}

namespace {
std::vector<std::string> image_files_in(const fs::path& folder, std::error_code& ec) {
    std::vector<std::string> files;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code type_ec;
        if (it->is_regular_file(type_ec) && is_image_file(it->path())) files.push_back(it->path().string());
    }
    std::sort(files.begin(), files.end(), natural_less);
    return files;
}
}  // namespace

bool has_image_files(const fs::path& folder) {
    std::error_code ec;
    return fs::is_directory(folder, ec) && !image_files_in(folder, ec).empty() && !ec;
}

Result<std::vector<std::string>> list_image_files(const fs::path& folder) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return make_error(folder.string() + ": no such folder");
    auto files = image_files_in(folder, ec);
    if (ec) return make_error(folder.string() + ": cannot list: " + ec.message());
    if (files.empty()) return make_error(folder.string() + ": holds no image files (png, jpg, pgm, ...)");
    return files;
}

Result<std::vector<SequenceImage>> timed_images(const fs::path& folder, const fs::path& times_file,
                                                std::size_t time_field) {
    auto files = list_image_files(folder);
    if (!files) return files.error();
    auto times = read_times_file(times_file.string(), time_field);
    if (!times) return times.error();
    if (times->size() != files->size()) {
        return make_error(times_file.string() + ": has " + std::to_string(times->size()) + " timestamps but " +
                          folder.string() + " has " + std::to_string(files->size()) + " images");
    }
    std::vector<SequenceImage> images;
    images.reserve(files->size());
    for (std::size_t i = 0; i < files->size(); ++i) images.push_back(SequenceImage{(*files)[i], (*times)[i]});
    return images;
}

}  // namespace kuupvo::capture::replay
