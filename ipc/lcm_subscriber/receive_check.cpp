#include "ipc/lcm_subscriber/receive_check.hpp"

namespace kuupvo::ipc {

Status check_lcm_receives(lcm::LCM& lcm, const std::string& url) {
    if (lcm.getFileno() >= 0) return {};
    return make_error("LCM cannot receive on " + url +
                      ": its self test (a message to its own multicast group) did not come back; check the route "
                      "to the group (README: where LCM's multicast goes) and any firewall or systemd "
                      "IPAddressDeny= in the way");
}

}  // namespace kuupvo::ipc
