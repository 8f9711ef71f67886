#pragma once
// ioctl(2) for V4L2 calls, retried while a signal interrupts it (EINTR), as every V4L2 client must.
#include <cerrno>

#include <sys/ioctl.h>

namespace kuupvo::capture {

inline int xioctl(int fd, unsigned long request, void* arg) {
    int rc;
    do {
        rc = ioctl(fd, request, arg);
    } while (rc == -1 && errno == EINTR);
    return rc;
}

}  // namespace kuupvo::capture
