#pragma once
// A datagram socket standing in for systemd's notify socket: while it lives, NOTIFY_SOCKET and WATCHDOG_USEC point
// at it (WATCHDOG_PID unset, so this process and the children it starts count as the service).
#include <string>
#include <vector>

namespace kuupvo::test {

class FakeNotifySocket {
public:
    FakeNotifySocket(const std::string& path, const char* watchdog_usec);
    ~FakeNotifySocket();
    FakeNotifySocket(const FakeNotifySocket&) = delete;
    FakeNotifySocket& operator=(const FakeNotifySocket&) = delete;

    bool bound() const { return bound_; }
    /// Every datagram received since the last call, without waiting.
    std::vector<std::string> received();
    /// Datagrams as they come, for at most `timeout_s`, until one equals `wanted`; all of them, `wanted` last when
    /// it came.
    std::vector<std::string> receive_until(const std::string& wanted, double timeout_s);

private:
    std::string path_;
    int fd_ = -1;
    bool bound_ = false;
};

}  // namespace kuupvo::test
