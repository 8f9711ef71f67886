#include "tools/dashboard/dashboard_options.hpp"

#include <charconv>
#include <filesystem>

namespace kuupvo::dashboard {

namespace fs = std::filesystem;

const char* dashboard_usage() {
    return "usage: kuupvo-dashboard [--listen ADDR:PORT] [--lcm-url URL] [--page-dir DIR]\n"
           "\n"
           "  Serves one page that shows kuupvod live: the annotated preview (VO_PREVIEW), the trajectory from above,\n"
           "  the tracking state, the scale, slip and the loop's health (VO_POSE, VO_STATUS, VO_SLIP). Read-only.\n"
           "\n"
           "  --listen ADDR:PORT   where to serve (default 127.0.0.1:8090: this machine only). 0.0.0.0:PORT serves\n"
           "                       every network the machine is on, to anyone who can reach it (no login)\n"
           "  --lcm-url URL        the LCM URL kuupvod publishes on (default: $LCM_DEFAULT_URL, then\n"
           "                       udpm://239.255.76.67:7667?ttl=0)\n"
           "  --page-dir DIR       the page's files (default: the installed ones)\n"
           "  --help               this text\n";
}

Result<DashboardOptions> parse_dashboard_options(const std::vector<std::string>& args) {
    DashboardOptions out;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        if (arg == "--help" || arg == "-h") {
            out.help = true;
            continue;
        }
        if (arg != "--listen" && arg != "--lcm-url" && arg != "--page-dir")
            return make_error("unknown argument '" + arg + "' (see --help)");
        if (i + 1 >= args.size()) return make_error(arg + " needs a value");
        const std::string& value = args[++i];
        if (arg == "--lcm-url") {
            out.lcm_url = value;
        } else if (arg == "--page-dir") {
            out.page_dir = value;
        } else {
            const auto colon = value.rfind(':');
            int port = 0;
            const char* port_end = value.data() + value.size();
            if (colon == std::string::npos || colon == 0 ||
                std::from_chars(value.data() + colon + 1, port_end, port).ptr != port_end ||
                colon + 1 == value.size() || port < 1 || port > 65535)
                return make_error("--listen: '" + value + "' is not ADDR:PORT (e.g. 127.0.0.1:8090, port 1-65535)");
            out.host = value.substr(0, colon);
            out.port = port;
        }
    }
    return out;
}

std::string default_page_dir(const std::string& executable) {
    const fs::path bin = fs::path(executable).parent_path();
    const fs::path installed = bin.parent_path() / "share" / "kuupvo" / "dashboard";
    if (fs::exists(installed / "index.html")) return installed.string();
    return (bin.parent_path().parent_path() / "tools" / "dashboard" / "page").string();
}

}  // namespace kuupvo::dashboard
