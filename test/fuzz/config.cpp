// libFuzzer target: kuupvod's config loader over any file (`make fuzz`). A bad document must give an error, never
// an exception, an abort or a fault.
#include <cstddef>
#include <cstdint>

#include "daemon/kuupvod_config.hpp"
#include "test/fuzz/fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = kuupvo::fuzz::scratch_folder() / "kuupvod.json";
    kuupvo::fuzz::write_file(file, kuupvo::fuzz::as_text(data, size));
    auto config = kuupvo::daemon::load_config(file.string());
    if (config) (void)kuupvo::daemon::config_to_json(*config).dump();  // what --print-config would write
    return 0;
}
