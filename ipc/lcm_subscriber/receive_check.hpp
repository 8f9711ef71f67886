#pragma once
// Whether an LCM instance can receive, asked once before subscribing. LCM 1.3.1 sets its receive path up lazily, at
// the first subscription, fileno or handle call; for udpm:// that includes a self test (a message sent to its own
// group must come back), which blocks for about 10 s when it fails and is tried again at every later call, and
// lcm_handle_timeout() then aborts the process (FD_SET on fd -1). A multicast group routed but filtered (a firewall,
// systemd's IPAddressDeny=) passes lcm_create() and fails only here.
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "common/result.hpp"

namespace kuupvo::ipc {

/// Sets up `lcm`'s receive path now; an error naming `url` and the likely causes when it cannot receive. Never
/// call handle() or handleTimeout() on an instance this rejected.
Status check_lcm_receives(lcm::LCM& lcm, const std::string& url);

}  // namespace kuupvo::ipc
