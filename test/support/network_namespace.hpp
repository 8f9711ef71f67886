#pragma once
// A private network namespace for tests that send LCM multicast: nothing they send leaves it.
#include <string>

namespace kuupvo::test {

/// Whether this process may make a private network namespace (root, or a user namespace); probed once, in a child,
/// so nothing here changes. When not, `why` says what failed.
bool can_make_network_namespace(std::string* why = nullptr);

/// Moves the calling process (a forked child) into a fresh network namespace whose loopback is up and carries LCM's
/// default multicast group 239.255.76.67, as
///     unshare -n sh -c 'ip link set lo up; ip link set lo multicast on; ip route add 239.255.76.67/32 dev lo'
/// would. False when the namespace or the route could not be made.
bool enter_private_multicast_namespace();

}  // namespace kuupvo::test
