#include <doctest/doctest.h>

#include <array>
#include <string>
#include <vector>

#include "common/config/markdown_reference.hpp"

namespace cfg = kuupvo::config;

namespace {
enum class Colour { red, green };
constexpr std::array<cfg::Name<Colour>, 2> kColours{{{"red", Colour::red}, {"green", Colour::green}}};

struct Retry {
    double initial_s = 0.5;
    double max_s = 10;
};
struct Camera {
    int width = 1280;
    double fx = 640;
    std::vector<double> distortion;
    Retry retry;
};
struct Root {
    bool enabled = true;
    std::string name;
    std::string device = "/dev/video0";
    Colour colour = Colour::green;
    Camera camera;
};

template <class V>
void describe(V& v, Retry& c) {
    v.field("initial_s", c.initial_s, cfg::Range<double>{0.01, 60}, cfg::Doc("first wait").unit("s"));
    v.field("max_s", c.max_s, cfg::Range<double>{0.01, 1e6}, cfg::Doc("cap of the waits").unit("s"));
    v.check(c.initial_s <= c.max_s, "max_s", "must not be smaller than initial_s");
}
template <class V>
void describe(V& v, Camera& c) {
    v.field("width", c.width, cfg::Range<int>{1, 16384}, cfg::Doc("image width").unit("px"));
    v.field("fx", c.fx, cfg::Range<double>{1e-3, 1e6}, cfg::Doc("focal length | x").unit("px").tuned_on("KITTI"));
    v.field("distortion", c.distortion, cfg::Doc("coefficients"));
    v.check(true, "distortion", "");
    v.section("retry", c.retry);
}
template <class V>
void describe(V& v, Root& c) {
    v.field("enabled", c.enabled, cfg::Doc("run at all"));
    v.field("name", c.name, cfg::Doc("a name"));
    v.field("device", c.device, cfg::Doc("the device"));
    v.choice("colour", c.colour, kColours, cfg::Doc("which colour"));
    v.section("camera", c.camera, cfg::Doc("The camera's calibration."));
}

struct Undocumented {
    int n = 3;
    Colour colour = Colour::red;
};
template <class V>
void describe(V& v, Undocumented& c) {
    v.field("n", c.n, cfg::Range<int>{0, 10});
    v.choice("colour", c.colour, kColours, cfg::Doc("which colour"));
    v.check(c.n > 0, "m", "must be positive");
}

struct Prose {
    Retry retry;
};
template <class V>
void describe(V& v, Prose& c) {
    v.section("retry", c.retry,
              cfg::Doc("A paragraph long enough to wrap at the line width of the reference, and whose next word, a "
                       "lone dash, would now start a - list if it began a line, and then goes on.\n\n"
                       "A second paragraph, which is long enough to run past the line width inside a code span such "
                       "as `the one that starts here and goes on` to the end."));
}
}  // namespace

TEST_CASE("config reference: a table per section with a text; a section without one joins its parent's table") {
    auto reference = cfg::markdown_reference(Root{});
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    CHECK(*reference ==
          "| key | type, range, unit | default | meaning |\n"
          "|---|---|---|---|\n"
          "| `enabled` | boolean | `true` | run at all |\n"
          "| `name` | string | empty | a name |\n"
          "| `device` | string | `/dev/video0` | the device |\n"
          "| `colour` | `red`, `green` | `green` | which colour |\n"
          "\n"
          "## `camera`\n"
          "\n"
          "The camera's calibration.\n"
          "\n"
          "| key | type, range, unit | default | meaning |\n"
          "|---|---|---|---|\n"
          "| `camera.width` | integer, [1, 16384] px | 1280 | image width |\n"
          "| `camera.fx` | number, [0.001, 1e6] px | 640 (tuned on: KITTI) | focal length \\| x |\n"
          "| `camera.distortion` | array of numbers | `[]` | coefficients |\n"
          "| `camera.retry.initial_s` | number, [0.01, 60] s | 0.5 | first wait |\n"
          "| `camera.retry.max_s` | number, [0.01, 1e6] s; must not be smaller than initial_s | 10 | "
          "cap of the waits |\n");
}

TEST_CASE("config reference: the defaults shown are the values visited") {
    Root changed;
    changed.colour = Colour::red;
    changed.camera.fx = 1e-8;
    changed.camera.distortion = {0.25, -1.5e-7};
    auto reference = cfg::markdown_reference(changed);
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    CHECK(reference->find("| `colour` | `red`, `green` | `red` |") != std::string::npos);
    CHECK(reference->find("| 1e-8 (tuned on: KITTI) |") != std::string::npos);
    CHECK(reference->find("| `[0.25, -1.5e-7]` |") != std::string::npos);
}

TEST_CASE("config reference: a key without a meaning and a rule naming no key are errors") {
    auto reference = cfg::markdown_reference(Undocumented{});
    REQUIRE_FALSE(reference.ok());
    CHECK(reference.message() ==
          "n: no meaning (the config::Doc of its describe() call)\n"
          "m: a v.check() names this key, which has no field");
}

TEST_CASE("config reference: paragraphs wrap at 120 columns, not in a code span nor before a word opening a block") {
    auto reference = cfg::markdown_reference(Prose{});
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    CHECK(reference->rfind("## `retry`\n"
                           "\n"
                           "A paragraph long enough to wrap at the line width of the reference, and whose next word, a "
                           "lone dash, would now start a -\n"
                           "list if it began a line, and then goes on.\n"
                           "\n"
                           "A second paragraph, which is long enough to run past the line width inside a code span "
                           "such as `the one that starts here and goes on`\n"
                           "to the end.\n"
                           "\n"
                           "| key |",
                           0) == 0);
}
