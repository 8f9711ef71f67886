#include "test/support/fake_notify_socket.hpp"

#include <chrono>
#include <cstdlib>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

namespace kuupvo::test {

FakeNotifySocket::FakeNotifySocket(const std::string& path, const char* watchdog_usec) : path_(path) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.copy(address.sun_path, sizeof(address.sun_path) - 1);
    bound_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
    setenv("NOTIFY_SOCKET", path.c_str(), 1);
    setenv("WATCHDOG_USEC", watchdog_usec, 1);
    unsetenv("WATCHDOG_PID");
}

FakeNotifySocket::~FakeNotifySocket() {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    if (fd_ >= 0) close(fd_);
    unlink(path_.c_str());
}

std::vector<std::string> FakeNotifySocket::received() {
    std::vector<std::string> out;
    char buffer[4096];
    while (true) {
        const ssize_t n = recv(fd_, buffer, sizeof(buffer), 0);
        if (n < 0) break;
        out.emplace_back(buffer, static_cast<std::size_t>(n));
    }
    return out;
}

std::vector<std::string> FakeNotifySocket::receive_until(const std::string& wanted, double timeout_s) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    std::vector<std::string> out;
    while (Clock::now() < deadline) {
        pollfd p{fd_, POLLIN, 0};
        poll(&p, 1, 50);
        for (std::string& message : received()) {
            out.push_back(std::move(message));
            if (out.back() == wanted) return out;
        }
    }
    return out;
}

}  // namespace kuupvo::test
