#include "test/support/network_namespace.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

namespace kuupvo::test {

namespace {
struct Probe {
    bool ok = false;
    std::string why;
};

Probe probe_network_namespace() {
    Probe probe;
    const pid_t child = fork();
    if (child == 0) {
        if (unshare(CLONE_NEWNET) != 0) _exit(1);
        _exit(std::system("ip link show lo >/dev/null 2>&1") == 0 ? 0 : 2);
    }
    int status = 0;
    probe.ok = child > 0 && waitpid(child, &status, 0) == child && WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!probe.ok) {
        probe.why = child < 0 ? std::string("fork failed: ") + std::strerror(errno)
                    : WIFEXITED(status) && WEXITSTATUS(status) == 1
                        ? "unshare(CLONE_NEWNET) is not permitted (not root?)"
                        : "the `ip` command is missing or fails";
    }
    return probe;
}
}  // namespace

bool can_make_network_namespace(std::string* why) {
    static const Probe probe = probe_network_namespace();  // once per test run
    if (why) *why = probe.why;
    return probe.ok;
}

bool enter_private_multicast_namespace() {
    if (unshare(CLONE_NEWNET) != 0) return false;
    return std::system("ip link set lo up && ip link set lo multicast on && ip route add 239.255.76.67/32 dev lo") == 0;
}

}  // namespace kuupvo::test
