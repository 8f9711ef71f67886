// Found by the lcm_messages fuzz target (make fuzz): lcm-gen's decoders took a string length of 0 or below from the
// wire; the Makefile's LCM_STRING_CHECK bounds it in every generated decoder.
#include <doctest/doctest.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <string>
#include <vector>

#include <kuupvo/status_t.hpp>

TEST_CASE("LCM decoding: a string length of 0, -1 or INT32_MIN is a message that does not decode") {
    kuupvo::status_t sent{};
    sent.message = "tracking";
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(sent.getEncodedSize()));
    REQUIRE(sent.encode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
    kuupvo::status_t received{};
    REQUIRE(received.decode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
    CHECK(received.message == "tracking");

    // The message's length field: big-endian 9 ("tracking" and its NUL) right before the text.
    const std::string text = "tracking";
    const auto at = std::search(bytes.begin(), bytes.end(), text.begin(), text.end());
    REQUIRE(at != bytes.end());
    const auto length_at = static_cast<std::size_t>(at - bytes.begin()) - 4;
    CHECK(bytes[length_at + 3] == 9);
    for (const std::int32_t length : {0, -1, INT_MIN}) {
        CAPTURE(length);
        std::vector<std::uint8_t> bad = bytes;
        const auto value = static_cast<std::uint32_t>(length);
        for (int b = 0; b < 4; ++b)
            bad[length_at + static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(value >> (24 - 8 * b));
        kuupvo::status_t decoded{};
        CHECK(decoded.decode(bad.data(), 0, static_cast<int>(bad.size())) < 0);
    }
}
