#include <doctest/doctest.h>

#include <lcm/lcm-cpp.hpp>

#include "ipc/lcm_subscriber/receive_check.hpp"

// The failing side (a udpm group that is routed but filtered, as systemd's IPAddressDeny= does it) needs a filter
// this machine's tests cannot set up; the system test's VM checks it (test/system/inside.sh, lcm-filtered-reported).
TEST_CASE("LCM receive check: an instance that can receive passes, and can be handled afterwards") {
    lcm::LCM lcm("memq://");
    REQUIRE(lcm.good());
    CHECK(kuupvo::ipc::check_lcm_receives(lcm, "memq://"));
    CHECK(lcm.handleTimeout(0) == 0);
}
