#include "common/text_file.hpp"

#include <fstream>

namespace kuupvo {

Status write_text_file(const std::string& file, const std::string& text) {
    std::ofstream out(file, std::ios::binary);
    out << text;
    out.close();
    if (!out) return make_error("cannot write " + file);
    return {};
}

}  // namespace kuupvo
