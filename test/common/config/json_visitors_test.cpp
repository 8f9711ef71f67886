#include <doctest/doctest.h>

#include <array>

#include "common/camera_calibration.hpp"
#include "common/config/json_visitors.hpp"

namespace cfg = kuupvo::config;
using nlohmann::json;

namespace {
enum class Colour { red, green };
constexpr std::array<cfg::Name<Colour>, 2> kColours{{{"red", Colour::red}, {"green", Colour::green}}};

struct Inner {
    int n_features = 1000;
    double ratio = 0.8;
};
struct Outer {
    bool enabled = true;
    std::string name = "x";
    Colour colour = Colour::red;
    Inner inner;
    double low = 1, high = 2;
};

template <class V>
void describe(V& v, Inner& c) {
    v.field("n_features", c.n_features, cfg::Range<int>{1, 100000});
    v.field("ratio", c.ratio, cfg::Range<double>{0.0, 1.0});
}
template <class V>
void describe(V& v, Outer& c) {
    v.field("enabled", c.enabled);
    v.field("name", c.name);
    v.choice("colour", c.colour, kColours);
    v.section("inner", c.inner);
    v.field("low", c.low, cfg::Range<double>{0, 10});
    v.field("high", c.high, cfg::Range<double>{0, 10});
    v.check(c.low < c.high, "low", "must be smaller than high");
}

std::string read_error(const json& j) {
    auto r = cfg::read(j, Outer{}, "vo");
    REQUIRE_FALSE(r.ok());
    return r.message();
}
}  // namespace

TEST_CASE("config: missing keys keep their defaults") {
    auto r = cfg::read(json::object(), Outer{});
    REQUIRE(r.ok());
    CHECK(r->inner.n_features == 1000);
    CHECK(r->colour == Colour::red);
}

TEST_CASE("config: values are read") {
    auto r = cfg::read(
        json::parse(R"({"enabled": false, "colour": "green", "inner": {"n_features": 5, "ratio": 0.5}})"), Outer{});
    REQUIRE(r.ok());
    CHECK_FALSE(r->enabled);
    CHECK(r->colour == Colour::green);
    CHECK(r->inner.n_features == 5);
    CHECK(r->inner.ratio == 0.5);
}

TEST_CASE("config: every error kind names the full path and what was expected") {
    CHECK(read_error(json::parse(R"({"inner": {"n_features": -5}})")) ==
          "vo.inner.n_features: -5 is not in [1, 100000]");
    CHECK(read_error(json::parse(R"({"inner": {"n_features": 2.5}})")) ==
          "vo.inner.n_features: expected an integer, got a number (2.5)");
    CHECK(read_error(json::parse(R"({"enabled": "yes"})")) ==
          "vo.enabled: expected true or false, got a string (\"yes\")");
    CHECK(read_error(json::parse(R"({"colour": "blue"})")) == "vo.colour: 'blue' is not one of: red, green");
    CHECK(read_error(json::parse(R"({"inner": 3})")) == "vo.inner: expected an object, got an integer (3)");
    CHECK(read_error(json::parse(R"({"low": 5, "high": 4})")) == "vo.low: must be smaller than high");
    const std::string unknown = read_error(json::parse(R"({"inner": {"n_feature": 10}})"));
    CHECK(unknown.find("vo.inner.n_feature: unknown key (did you mean 'n_features'?)") == 0);
    CHECK(read_error(json::parse(R"({"inner": {"ratio": 1.5}})")) == "vo.inner.ratio: 1.5 is not in [0.0, 1.0]");
}

TEST_CASE("config: a key that moved is refused with a message naming its new key") {
    const cfg::MovedKey moved[] = {{"vo.inner.n_feature_count", "vo.inner.n_features"}, {"vo.old", "vo.inner"}};
    auto r = cfg::read(json::parse(R"({"old": {}, "inner": {"n_feature_count": 10, "n_featurs": 10}})"), Outer{}, "vo",
                       moved);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("vo.inner.n_feature_count: this key moved to vo.inner.n_features\n") != std::string::npos);
    CHECK(r.message().find("vo.old: this key moved to vo.inner") != std::string::npos);
    // Keys that are not in the table are unknown as before.
    CHECK(r.message().find("vo.inner.n_featurs: unknown key (did you mean 'n_features'?)") != std::string::npos);
    auto fine = cfg::read(json::parse(R"({"inner": {"n_features": 10}})"), Outer{}, "vo", moved);
    CHECK(fine.ok());
}

TEST_CASE("config: all errors of a document are reported together") {
    const std::string message = read_error(json::parse(R"({"enabled": 1, "bogus": 2, "inner": {"ratio": -1}})"));
    CHECK(message.find("vo.enabled") != std::string::npos);
    CHECK(message.find("vo.bogus: unknown key") != std::string::npos);
    CHECK(message.find("vo.inner.ratio") != std::string::npos);
}

TEST_CASE("config: written defaults read back to the same values") {
    Outer changed;
    changed.colour = Colour::green;
    changed.inner.ratio = 0.25;
    const nlohmann::ordered_json written = cfg::write(changed);
    CHECK(written["colour"] == "green");
    auto back = cfg::read(json::parse(written.dump()), Outer{});
    REQUIRE(back.ok());
    CHECK(back->colour == Colour::green);
    CHECK(back->inner.ratio == 0.25);
    CHECK(cfg::write(*back) == written);
}

TEST_CASE("config: syntax errors give line and column") {
    auto r = cfg::parse_text("{\n  \"a\": 1,\n  \"b\": }\n", "x.json");
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().rfind("x.json:3:", 0) == 0);
    CHECK_FALSE(cfg::parse_file("/nonexistent/kuupvo.json").ok());
}

TEST_CASE("config: a number that overflows a double is an error, not an abort") {
    auto r = cfg::parse_text("{\"vo\": {\"ba\": {\"huber_px\": 1e400}}}", "big.json");
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().rfind("big.json: not valid JSON: ", 0) == 0);
    CHECK(r.message().find("1e400") != std::string::npos);
    CHECK(cfg::parse_text("{\"x\": 1e300, \"y\": -1e-400}", "ok.json").ok());  // large and underflowing: fine
}

TEST_CASE("config: nesting deeper than kMaxJsonNesting is refused with its position; brackets in strings count not") {
    const int deep = 100000;
    const std::string nested = "{\"a\": " + std::string(deep, '[') + std::string(deep, ']') + "}";
    auto r = cfg::parse_text(nested, "deep.json");
    REQUIRE_FALSE(r.ok());
    // The brace is level 1, so the 64th bracket, at column 6 + 64, is the first level too deep.
    const std::string limit = std::to_string(cfg::kMaxJsonNesting);
    CHECK(r.message() == "deep.json:1:" + std::to_string(6 + cfg::kMaxJsonNesting) +
                             ": not valid JSON: nested deeper than " + limit + " levels");
    const std::string at_limit = std::string(cfg::kMaxJsonNesting, '[') + std::string(cfg::kMaxJsonNesting, ']');
    CHECK(cfg::parse_text(at_limit, "limit.json").ok());
    const std::string in_string = "{\"a\": \"" + std::string(200, '[') + "\\\"{\"}";
    auto quoted = cfg::parse_text(in_string, "quoted.json");
    REQUIRE_MESSAGE(quoted.ok(), quoted.message());
    CHECK((*quoted)["a"].get<std::string>() == std::string(200, '[') + "\"{");
}

TEST_CASE("config: a key twice in one object is an error naming it with the line and column of the second") {
    const std::string text = "{\n  \"vo\": {\"ba\": {\"huber_px\": 1.5},\n         \"ba\": {\"enabled\": false}}\n}\n";
    auto r = cfg::parse_text(text, "twice.json");
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() ==
          "twice.json:3:10: the key \"ba\" appears twice in the same object (JSON readers differ on which one wins)");
    // The same key spelled with an escape is the same key.
    auto escaped = cfg::parse_text("{\"a\": 1, \"b\": 2, \"\\u0061\": 3}", "escaped.json");
    REQUIRE_FALSE(escaped.ok());
    CHECK(escaped.message().rfind("escaped.json:1:18: the key \"a\"", 0) == 0);
    // The same key in two objects, or a key's name as a value, is fine.
    CHECK(
        cfg::parse_text("{\"a\": {\"x\": 1}, \"b\": {\"x\": \"a\"}, \"c\": [{\"x\": 1}, {\"x\": 2}]}", "ok.json").ok());
}

TEST_CASE("config: a NUL character in a string, escaped as \\u0000, is an error with its position") {
    auto value = cfg::parse_text("{\"log\": {\"level\": \"info\"},\n \"frame_ring\": {\"name\": \"/ring\\u0000x\"}}",
                                 "nul.json");
    REQUIRE_FALSE(value.ok());
    CHECK(value.message() == "nul.json:2:31: a string holds a NUL character (\\u0000)");
    auto key = cfg::parse_text("{\"a\\u0000b\": 1}", "key.json");
    REQUIRE_FALSE(key.ok());
    CHECK(key.message().rfind("key.json:1:4: a string holds a NUL", 0) == 0);
    // An escaped backslash before "u0000" is no NUL.
    CHECK(cfg::parse_text("{\"a\": \"\\\\u0000\"}", "backslash.json").ok());
}

TEST_CASE("config: camera calibration checks its distortion size per model") {
    auto ok = cfg::read(json::parse(R"({"model": "kannala_brandt", "distortion": [0.1, 0.01, 0, 0]})"),
                        kuupvo::CameraCalibration{}, "camera");
    CHECK(ok.ok());
    auto bad = cfg::read(json::parse(R"({"model": "kannala_brandt", "distortion": [0.1]})"),
                         kuupvo::CameraCalibration{}, "camera");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message() == "camera.distortion: kannala_brandt takes 0 or 4 coefficients (k1 k2 k3 k4)");
}
