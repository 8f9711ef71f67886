// libFuzzer target: the LCM messages kuupvod and its tools decode: kuupvo.wheel_odometry_t (kuupvod subscribes to
// it, and turns each into a wheel reading), kuupvo.pose_t and kuupvo.status_t (kuupvo-listen, the dashboard). The
// input is a run of messages, each [type byte][length, 2 bytes little-endian][bytes], decoded as the subscribers
// do (LCM's transport is left out: its dispatch costs more than the decoding). Anything on the wire must be
// decoded or refused, never a fault or undefined behaviour.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <kuupvo/pose_t.hpp>
#include <kuupvo/status_t.hpp>
#include <kuupvo/wheel_odometry_t.hpp>

#include "ipc/lcm_subscriber/wheel_odometry_subscriber.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::optional<kuupvo::WheelOdometrySample> last;
    std::size_t at = 0;
    while (at + 3 <= size) {
        const int type = data[at] % 3;
        const std::size_t length = std::min<std::size_t>(data[at + 1] | data[at + 2] << 8, size - at - 3);
        const void* bytes = data + at + 3;
        at += 3 + length;
        if (type == 0) {
            kuupvo::wheel_odometry_t message{};
            if (message.decode(bytes, 0, static_cast<int>(length)) < 0) continue;
            if (auto sample = kuupvo::ipc::wheel_sample_from(message, last)) last = sample;
        } else if (type == 1) {
            kuupvo::pose_t message{};
            (void)message.decode(bytes, 0, static_cast<int>(length));
        } else {
            kuupvo::status_t message{};
            (void)message.decode(bytes, 0, static_cast<int>(length));
        }
    }
    return 0;
}
