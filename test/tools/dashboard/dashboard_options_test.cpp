#include <doctest/doctest.h>

#include "tools/dashboard/dashboard_options.hpp"

using kuupvo::dashboard::parse_dashboard_options;

TEST_CASE("dashboard options: this machine only by default; --listen is the operator's choice, checked") {
    const auto defaults = parse_dashboard_options({});
    REQUIRE(defaults.ok());
    CHECK(defaults->host == "127.0.0.1");
    CHECK(defaults->port == 8090);

    const auto everywhere =
        parse_dashboard_options({"--listen", "0.0.0.0:9000", "--lcm-url", "udpm://239.255.76.67:7667?ttl=1"});
    REQUIRE(everywhere.ok());
    CHECK(everywhere->host == "0.0.0.0");
    CHECK(everywhere->port == 9000);
    CHECK(everywhere->lcm_url == "udpm://239.255.76.67:7667?ttl=1");

    for (const char* bad : {"8090", ":8090", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536", "127.0.0.1:80x"}) {
        const auto refused = parse_dashboard_options({"--listen", bad});
        REQUIRE_FALSE(refused.ok());
        CHECK(refused.message() ==
              "--listen: '" + std::string(bad) + "' is not ADDR:PORT (e.g. 127.0.0.1:8090, port 1-65535)");
    }
    CHECK(parse_dashboard_options({"--listen"}).message() == "--listen needs a value");
    CHECK(parse_dashboard_options({"--serve-files"}).message() == "unknown argument '--serve-files' (see --help)");
}
