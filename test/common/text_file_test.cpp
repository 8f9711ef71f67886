#include <doctest/doctest.h>

#include <filesystem>

#include "common/text_file.hpp"
#include "test/support/data.hpp"

TEST_CASE("check_writable: a new file in a folder, an existing file, but not a missing folder or a folder") {
    kuupvo::test::TempDir dir;
    const std::string fresh = dir.file("summary.json");
    CHECK(kuupvo::check_writable(fresh).ok());
    CHECK_FALSE(std::filesystem::exists(fresh));  // the check leaves nothing behind
    REQUIRE(kuupvo::write_text_file(fresh, "{}\n").ok());
    CHECK(kuupvo::check_writable(fresh).ok());

    const auto missing = kuupvo::check_writable(dir.file("no-such-folder/out.tum"));
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.message().find("no folder") != std::string::npos);
    const auto folder = kuupvo::check_writable(dir.path());
    REQUIRE_FALSE(folder.ok());
    CHECK(folder.message().find("it is a folder") != std::string::npos);
}

TEST_CASE("check_writable_folder: an existing or a new folder under a writable one, but not a file or under one") {
    kuupvo::test::TempDir dir;
    CHECK(kuupvo::check_writable_folder(dir.path()).ok());
    CHECK(kuupvo::check_writable_folder(dir.file("new/deeper")).ok());
    CHECK_FALSE(std::filesystem::exists(dir.file("new")));  // the check creates nothing
    REQUIRE(kuupvo::write_text_file(dir.file("a-file"), "x\n").ok());
    const auto file = kuupvo::check_writable_folder(dir.file("a-file"));
    REQUIRE_FALSE(file.ok());
    CHECK(file.message() == "cannot write into " + dir.file("a-file") + ": it is not a folder");
    CHECK_FALSE(kuupvo::check_writable_folder(dir.file("a-file/under")).ok());
}
