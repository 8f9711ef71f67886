// The order of a folder's images: numbers in names by value.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "capture/replay/image_files.hpp"
#include "test/support/data.hpp"

using kuupvo::capture::replay::natural_less;

TEST_CASE("image files: natural order puts img_2 before img_10, with leading zeros and long numbers by value") {
    CHECK(natural_less("img_2.png", "img_10.png"));
    CHECK_FALSE(natural_less("img_10.png", "img_2.png"));
    CHECK(natural_less("000009.png", "000010.png"));
    CHECK(natural_less("a9b.png", "a10a.png"));
    CHECK(natural_less("img_2.png", "img_2a.png"));
    CHECK(natural_less("frame.png", "frame1.png"));
    // EuRoC's 19-digit nanosecond names: no overflow.
    CHECK(natural_less("1403715273262142976.png", "1403715273312143104.png"));
    CHECK(natural_less("999999999999999999999.png", "1000000000000000000000.png"));
    // Equal by value: a fixed order, so the sort is strict.
    CHECK(natural_less("img_01.png", "img_1.png") != natural_less("img_1.png", "img_01.png"));
    CHECK_FALSE(natural_less("img_1.png", "img_1.png"));
}

TEST_CASE("image files: a folder of img_0 ... img_59 is listed in frame order") {
    kuupvo::test::TempDir dir;
    for (int i = 59; i >= 0; --i) kuupvo::test::write_file(dir.file("img_" + std::to_string(i) + ".png"), "");
    auto files = kuupvo::capture::replay::list_image_files(dir.path());
    REQUIRE_MESSAGE(files.ok(), files.message());
    REQUIRE(files->size() == 60);
    for (int i = 0; i < 60; ++i)
        CHECK(std::filesystem::path((*files)[static_cast<std::size_t>(i)]).filename() ==
              "img_" + std::to_string(i) + ".png");
}
