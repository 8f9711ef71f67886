#include "test/support/ring_name.hpp"

#include <filesystem>

namespace kuupvo::test {

// Linux keeps POSIX shared memory in /dev/shm.
bool RingName::exists() const { return std::filesystem::exists("/dev/shm" + name); }

}  // namespace kuupvo::test
