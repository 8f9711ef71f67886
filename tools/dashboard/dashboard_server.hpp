#pragma once
// kuupvo-dashboard's HTTP side: one page (its files read once at start) and a read-only API over DashboardState.
// No endpoint changes anything, here or on the rover: every route is GET (HEAD), anything else is 405.
//   GET /, /dashboard.js, /dashboard.css   the page
//   GET /api/state                          the latest values and their ages (JSON)
//   GET /api/history                        the plots' last minutes (JSON)
//   GET /api/track?from=N                   trajectory points from index N on (JSON); N must be a count
//   GET /api/preview.jpg                    the newest preview (404 until one came)
//   GET /api/events                         Server-Sent Events: "state" with /api/state's JSON whenever something
//                                           arrived, at least once a second, at most kEventsPerSecond
// Unknown paths are 404, bad queries 400, each with a one-line text body.
#include <atomic>
#include <map>
#include <memory>
#include <string>

#include "common/clock.hpp"
#include "common/result.hpp"
#include "tools/dashboard/dashboard_state.hpp"

namespace httplib {
class Server;
}

namespace kuupvo::dashboard {

/// Event streams served at once; each holds one of the server's threads, so more would starve the page's requests.
inline constexpr int kMaxEventStreams = 4;
inline constexpr int kEventsPerSecond = 4;

/// The page's files, by the path they are served under.
using PageFiles = std::map<std::string, std::string>;
/// index.html, dashboard.js and dashboard.css from `folder`; an error names a missing one.
Result<PageFiles> read_page_files(const std::string& folder);

class DashboardServer {
public:
    /// `state` and `clock` must outlive the server.
    DashboardServer(DashboardState& state, PageFiles page, Clock& clock);
    ~DashboardServer();
    DashboardServer(const DashboardServer&) = delete;
    DashboardServer& operator=(const DashboardServer&) = delete;

    /// Binds `host`:`port` (0: a free port); an error says why it could not.
    Result<int> bind(const std::string& host, int port);
    /// Serves until stop(); call after bind().
    void serve();
    /// Ends serve() and every open event stream.
    void stop();

private:
    void install_routes();

    DashboardState& state_;
    PageFiles page_;
    Clock& clock_;
    std::unique_ptr<httplib::Server> server_;
    std::atomic<bool> stopping_{false};
    std::atomic<int> event_streams_{0};
};

}  // namespace kuupvo::dashboard
