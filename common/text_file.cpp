#include "common/text_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace kuupvo {

Result<std::string> read_text_file(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return make_error(file + ": cannot open for reading");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) return make_error(file + ": read error");
    return buffer.str();
}

Status write_text_file(const std::string& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary);
    out << text;
    out.close();
    if (!out) return make_error("cannot write " + file);
    return {};
}

Status check_writable(const std::string& file) {
    namespace fs = std::filesystem;
    std::error_code error;
    const fs::file_status status = fs::status(file, error);
    if (fs::exists(status)) {
        if (fs::is_directory(status)) return make_error("cannot write " + file + ": it is a folder");
        if (access(file.c_str(), W_OK) != 0) return make_error("cannot write " + file + ": " + std::strerror(errno));
        return {};
    }
    const fs::path folder = fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
    if (!fs::is_directory(folder, error)) return make_error("cannot write " + file + ": no folder " + folder.string());
    if (access(folder.c_str(), W_OK) != 0)
        return make_error("cannot write " + file + ": folder " + folder.string() + ": " + std::strerror(errno));
    return {};
}

Status check_writable_folder(const std::string& folder) {
    namespace fs = std::filesystem;
    std::error_code error;
    fs::path existing = fs::absolute(fs::path(folder), error);
    while (!existing.empty() && !fs::exists(existing, error) && existing != existing.parent_path())
        existing = existing.parent_path();
    if (!fs::is_directory(existing, error)) return make_error("cannot write into " + folder + ": it is not a folder");
    if (access(existing.c_str(), W_OK) != 0)
        return make_error("cannot write into " + folder + ": " + existing.string() + ": " + std::strerror(errno));
    return {};
}

}  // namespace kuupvo
