// libFuzzer target: the pose files of ground truths and of kuupvod's --trajectory (TUM, KITTI poses with and
// without times, EuRoC csv). The first byte picks the format, the rest is the file. A bad file must give an error,
// never an exception, an abort or a fault.
#include <cstddef>
#include <cstdint>

#include "common/trajectory/trajectory_io.hpp"
#include "test/fuzz/fuzz_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const auto file = (kuupvo::fuzz::scratch_folder() / "poses.txt").string();
    const auto times = (kuupvo::fuzz::scratch_folder() / "times.txt").string();
    kuupvo::fuzz::write_file(file, kuupvo::fuzz::as_text(data + 1, size - 1));
    kuupvo::fuzz::write_file(times, "0.0\n0.1\n0.2\n");
    switch (data[0] % 4) {
        case 0: (void)kuupvo::read_tum(file); break;
        case 1: (void)kuupvo::read_kitti(file); break;
        case 2: (void)kuupvo::read_kitti(file, times); break;
        default: (void)kuupvo::read_euroc_csv(file); break;
    }
    return 0;
}
