#include "tools/dashboard/dashboard_server.hpp"

#include <charconv>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <httplib.h>

namespace kuupvo::dashboard {

namespace {
constexpr const char* kPageNames[][2] = {
    {"/", "index.html"}, {"/dashboard.js", "dashboard.js"}, {"/dashboard.css", "dashboard.css"}};

const char* content_type(const std::string& path) {
    if (path == "/dashboard.js") return "text/javascript; charset=utf-8";
    if (path == "/dashboard.css") return "text/css; charset=utf-8";
    return "text/html; charset=utf-8";
}

void text_reply(httplib::Response& response, int code, const std::string& text) {
    response.status = code;
    response.set_content(text + "\n", "text/plain; charset=utf-8");
}

void json_reply(httplib::Response& response, const nlohmann::json& body) {
    response.set_header("Cache-Control", "no-store");
    response.set_content(body.dump(), "application/json");
}
}  // namespace

Result<PageFiles> read_page_files(const std::string& folder) {
    PageFiles files;
    for (const auto& [path, name] : kPageNames) {
        const std::string file = folder + "/" + name;
        std::ifstream in(file, std::ios::binary);
        if (!in) return make_error("kuupvo-dashboard: cannot read the page file " + file + " (give --page-dir)");
        std::ostringstream text;
        text << in.rdbuf();
        files[path] = text.str();
    }
    return files;
}

DashboardServer::DashboardServer(DashboardState& state, PageFiles page, Clock& clock)
    : state_(state), page_(std::move(page)), clock_(clock), server_(std::make_unique<httplib::Server>()) {
    install_routes();
}

DashboardServer::~DashboardServer() { stop(); }

Result<int> DashboardServer::bind(const std::string& host, int port) {
    const int bound = port == 0 ? server_->bind_to_any_port(host) : (server_->bind_to_port(host, port) ? port : -1);
    if (bound < 0)
        return make_error("kuupvo-dashboard: cannot listen on " + host + ":" + std::to_string(port) +
                          " (in use, or not an address of this machine)");
    return bound;
}

void DashboardServer::serve() { server_->listen_after_bind(); }

void DashboardServer::stop() {
    stopping_ = true;
    server_->stop();
}

void DashboardServer::install_routes() {
    for (const auto& [path, name] : kPageNames) {
        server_->Get(path, [this, path = std::string(path)](const httplib::Request&, httplib::Response& response) {
            response.set_content(page_.at(path), content_type(path));
        });
    }
    server_->Get("/api/state", [this](const httplib::Request&, httplib::Response& response) {
        json_reply(response, state_.state_json(clock_.now(), false));
    });
    server_->Get("/api/history", [this](const httplib::Request&, httplib::Response& response) {
        json_reply(response, state_.state_json(clock_.now(), true)["history"]);
    });
    server_->Get("/api/track", [this](const httplib::Request& request, httplib::Response& response) {
        std::size_t from = 0;
        if (request.has_param("from")) {
            const std::string text = request.get_param_value("from");
            const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), from);
            if (text.empty() || error != std::errc() || end != text.data() + text.size())
                return text_reply(response, 400, "from: '" + text + "' is not a count of points");
        }
        for (const auto& [key, value] : request.params)
            if (key != "from") return text_reply(response, 400, "unknown query parameter '" + key + "'");
        json_reply(response, state_.track_json(from));
    });
    server_->Get("/api/preview.jpg", [this](const httplib::Request&, httplib::Response& response) {
        auto [number, jpeg] = state_.preview_jpeg();
        if (number == 0) return text_reply(response, 404, "no preview has arrived yet");
        response.set_header("Cache-Control", "no-store");
        response.set_content(std::move(jpeg), "image/jpeg");
    });
    server_->Get("/api/events", [this](const httplib::Request&, httplib::Response& response) {
        if (++event_streams_ > kMaxEventStreams) {
            --event_streams_;
            return text_reply(response, 503, "too many open event streams");
        }
        response.set_header("Cache-Control", "no-store");
        auto last_sent = std::make_shared<std::uint64_t>(0);
        auto last_time = std::make_shared<std::chrono::steady_clock::time_point>();
        response.set_chunked_content_provider(
            "text/event-stream",
            [this, last_sent, last_time](std::size_t, httplib::DataSink& sink) {
                // Wait for news (or a second, so that the page's ages move on), in short steps so stop() is heard.
                while (!stopping_) {
                    const auto now = std::chrono::steady_clock::now();
                    const bool changed = state_.version() != *last_sent;
                    if (now - *last_time >= std::chrono::seconds(1) ||
                        (changed && now - *last_time >= std::chrono::milliseconds(1000 / kEventsPerSecond)))
                        break;
                    std::this_thread::sleep_for(std::chrono::milliseconds(50));
                }
                if (stopping_) return false;
                *last_sent = state_.version();
                *last_time = std::chrono::steady_clock::now();
                const std::string event =
                    "event: state\ndata: " + state_.state_json(clock_.now(), false).dump() + "\n\n";
                return sink.write(event.data(), event.size());
            },
            [this](bool) { --event_streams_; });
    });
    // Read-only: nothing can be sent to the dashboard, let alone to the rover.
    const auto refuse = [](const httplib::Request&, httplib::Response& response) {
        response.set_header("Allow", "GET, HEAD");
        text_reply(response, 405, "kuupvo-dashboard is read-only: only GET");
    };
    server_->Post(".*", refuse);
    server_->Put(".*", refuse);
    server_->Delete(".*", refuse);
    server_->Patch(".*", refuse);
    server_->set_error_handler([](const httplib::Request& request, httplib::Response& response) {
        if (response.status == 404 && response.body.empty()) text_reply(response, 404, "no such page: " + request.path);
    });
}

}  // namespace kuupvo::dashboard
