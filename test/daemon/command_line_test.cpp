#include <doctest/doctest.h>

#include "daemon/command_line.hpp"

using kuupvo::daemon::Pace;
using kuupvo::daemon::parse_command_line;

TEST_CASE("kuupvod command line: replay at realtime pace with an LCM URL") {
    auto parsed = parse_command_line({"--config", "k.json", "--replay", "/data/00", "--pace", "realtime", "--lcm-url",
                                      "memq://", "--trajectory", "out.tum", "--summary-json", "summary.json"});
    REQUIRE_MESSAGE(parsed.ok(), parsed.message());
    CHECK(parsed->pace == Pace::realtime);
    CHECK(parsed->trajectory_file == "out.tum");
    CHECK(parsed->summary_json_file == "summary.json");
    CHECK(parsed->lcm_url == "memq://");
    CHECK(parsed->replay_path == "/data/00");

    kuupvo::daemon::KuupvodConfig config;
    config.lcm.url = "udpm://239.255.76.67:7600?ttl=0";
    kuupvo::daemon::apply_overrides(*parsed, config);
    CHECK(config.lcm.url == "memq://");  // the flag wins over the file
}

TEST_CASE("kuupvod command line: errors name the argument") {
    CHECK(parse_command_line({"--pace", "slow"}).message().find("--pace: 'slow'") != std::string::npos);
    CHECK(parse_command_line({"--lcm-url"}).message().find("--lcm-url needs an LCM URL") != std::string::npos);
    CHECK(parse_command_line({"--summary-json"}).message().find("--summary-json needs a path") != std::string::npos);
    CHECK(parse_command_line({"--trajectory", "x.tum"}).message().find("needs --replay") != std::string::npos);
    CHECK(parse_command_line({"--frobnicate"}).message().find("unknown argument '--frobnicate'") != std::string::npos);

    CHECK(parse_command_line({"--pace", "realtime"}).message() ==
          "--pace needs --replay (a camera delivers frames at its own pace)");

    auto defaults = parse_command_line({});
    REQUIRE(defaults.ok());
    CHECK(defaults->pace == Pace::live);  // no --replay: the camera
    kuupvo::daemon::KuupvodConfig config;
    config.lcm.url = "memq://";
    kuupvo::daemon::apply_overrides(*defaults, config);
    CHECK(config.lcm.url == "memq://");  // no flag: the file's URL stays
}
