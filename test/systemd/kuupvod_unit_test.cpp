#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test/support/data.hpp"

namespace fs = std::filesystem;

namespace {

bool have_systemd_analyze() { return std::system("command -v systemd-analyze >/dev/null 2>&1") == 0; }

/// Runs a shell command; returns its stdout and stderr together.
std::string output_of(const std::string& command) {
    std::string out;
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return "popen failed";
    char buffer[4096];
    while (std::fgets(buffer, sizeof(buffer), pipe)) out += buffer;
    pclose(pipe);
    return out;
}

/// The unit as `make install` writes it, pointing at the kuupvod of this build (verify checks that it exists).
std::string installed_unit(const kuupvo::test::TempDir& dir) {
    std::ifstream in(kuupvo::test::source_path("systemd/kuupvod.service.in"));
    std::ostringstream text;
    text << in.rdbuf();
    const char* build = std::getenv("KUUPVO_BUILD");
    const std::string bindir = fs::absolute(fs::path(build ? build : "build") / "bin").string();
    std::string unit = text.str();
    for (auto at = unit.find("@bindir@"); at != std::string::npos; at = unit.find("@bindir@", at))
        unit.replace(at, 8, bindir);
    const std::string file = dir.file("kuupvod.service");
    kuupvo::test::write_file(file, unit);
    return file;
}

}  // namespace

TEST_CASE("systemd unit: `systemd-analyze verify` has nothing to say" * doctest::skip(!have_systemd_analyze())) {
    kuupvo::test::TempDir dir;
    const std::string unit = installed_unit(dir);
    REQUIRE(unit.find("@bindir@") == std::string::npos);
    CHECK(output_of("systemd-analyze verify '" + unit + "'") == "");
}

TEST_CASE("systemd unit: `systemd-analyze security --offline=yes` rates the exposure 2.0 or less" *
          doctest::skip(!have_systemd_analyze())) {
    kuupvo::test::TempDir dir;
    const std::string report = output_of("systemd-analyze security --offline=yes '" + installed_unit(dir) + "'");
    const std::string label = "Overall exposure level for kuupvod.service: ";
    const auto at = report.find(label);
    REQUIRE_MESSAGE(at != std::string::npos, report);
    const double exposure = std::strtod(report.c_str() + at + label.size(), nullptr);
    CHECK_MESSAGE(exposure <= 2.0, report);
    CHECK(exposure >= 0.0);
}

TEST_CASE("systemd unit: the settings the daemon relies on are there") {
    std::ifstream in(kuupvo::test::source_path("systemd/kuupvod.service.in"));
    std::ostringstream text;
    text << in.rdbuf();
    const std::string unit = text.str();
    for (const char* line :
         {"Type=notify", "Restart=on-failure", "User=kuupvo", "SupplementaryGroups=video",
          "ConfigurationDirectory=kuupvo", "ProtectSystem=strict", "ReadWritePaths=/dev/shm", "RemoveIPC=no",
          "RestrictAddressFamilies=AF_UNIX AF_INET AF_NETLINK", "DeviceAllow=char-video4linux rw",
          "DeviceAllow=char-media rw", "ExecStart=@bindir@/kuupvod --config /etc/kuupvo/kuupvod.json"}) {
        CHECK_MESSAGE(unit.find(std::string("\n") + line + "\n") != std::string::npos, line);
    }
    CHECK(unit.find("DynamicUser=yes") == std::string::npos);
    // An IP address filter blocks LCM's receive path (its self test) and so the wheel odometry: the unit's comment.
    CHECK(unit.find("\nIPAddressDeny=") == std::string::npos);
    const auto watchdog = unit.find("\nWatchdogSec=");
    REQUIRE(watchdog != std::string::npos);
    CHECK(std::strtod(unit.c_str() + watchdog + 13, nullptr) > 0);

    std::ifstream users_in(kuupvo::test::source_path("systemd/kuupvod.sysusers.conf"));
    std::ostringstream users;
    users << users_in.rdbuf();
    CHECK(users.str().find("\nu kuupvo ") != std::string::npos);
    CHECK(users.str().find("\nm kuupvo video\n") != std::string::npos);

    // The device groups DeviceAllow names exist only once their drivers are loaded, before the unit starts.
    std::ifstream modules_in(kuupvo::test::source_path("systemd/kuupvod.modules-load.conf"));
    std::ostringstream modules;
    modules << modules_in.rdbuf();
    CHECK(modules.str().find("\nvideodev\n") != std::string::npos);
    CHECK(modules.str().find("\nmc\n") != std::string::npos);
}
