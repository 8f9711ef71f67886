#pragma once
// kuupvo-dashboard's command line.
#include <string>
#include <vector>

#include "common/result.hpp"

namespace kuupvo::dashboard {

struct DashboardOptions {
    std::string host = "127.0.0.1";  ///< this machine only, unless the operator chooses otherwise
    int port = 8090;
    std::string lcm_url;   ///< empty: $LCM_DEFAULT_URL, else LCM's default
    std::string page_dir;  ///< empty: the installed page, else the source tree's (a build tree's program)
    bool help = false;
};

/// Parses argv (without the program name); an error names the bad argument.
Result<DashboardOptions> parse_dashboard_options(const std::vector<std::string>& args);

/// The page's folder for a program at `executable`: PREFIX/share/kuupvo/dashboard beside PREFIX/bin, else the
/// source tree's tools/dashboard/page above build/bin.
std::string default_page_dir(const std::string& executable);

const char* dashboard_usage();

}  // namespace kuupvo::dashboard
