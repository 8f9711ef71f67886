// kuupvo-dashboard: the ground station's window on kuupvod (tools/dashboard/dashboard_server.hpp).
#include <csignal>
#include <filesystem>
#include <iostream>
#include <thread>

#include <pthread.h>

#include <kuupvo/pose_t.hpp>
#include <kuupvo/slip_t.hpp>
#include <kuupvo/status_t.hpp>

#include "common/clock.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "ipc/lcm_subscriber/message_subscription.hpp"
#include "tools/dashboard/dashboard_options.hpp"
#include "tools/dashboard/dashboard_server.hpp"

using namespace kuupvo;

int main(int argc, char** argv) {
    auto options = dashboard::parse_dashboard_options(std::vector<std::string>(argv + 1, argv + argc));
    if (!options) {
        std::cerr << "kuupvo-dashboard: " << options.message() << "\n" << dashboard::dashboard_usage();
        return 2;
    }
    if (options->help) {
        std::cout << dashboard::dashboard_usage();
        return 0;
    }
    const std::string page_dir = options->page_dir.empty()
                                     ? dashboard::default_page_dir(std::filesystem::read_symlink("/proc/self/exe"))
                                     : options->page_dir;
    auto page = dashboard::read_page_files(page_dir);
    if (!page) {
        std::cerr << page.message() << "\n";
        return 1;
    }
    const std::string url = ipc::resolve_lcm_url(options->lcm_url);
    lcm::LCM lcm(url);
    if (!lcm.good()) {
        std::cerr << "kuupvo-dashboard: LCM cannot open " << url << "\n";
        return 1;
    }

    // SIGINT and SIGTERM are taken by one thread that stops the server; every other thread has them blocked.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    Clock& clock = monotonic_clock();
    dashboard::DashboardState state;
    dashboard::DashboardServer server(state, std::move(*page), clock);
    auto port = server.bind(options->host, options->port);
    if (!port) {
        std::cerr << port.message() << "\n";
        return 1;
    }
    ipc::LcmChannelsConfig channels;
    ipc::MessageSubscription<kuupvo::pose_t> poses(lcm, channels.pose,
                                                   [&](const kuupvo::pose_t& m) { state.add_pose(m, clock.now()); });
    ipc::MessageSubscription<kuupvo::status_t> statuses(lcm, channels.status, [&](const kuupvo::status_t& m) {
        state.add_status(m, clock.now());
    });
    ipc::MessageSubscription<kuupvo::slip_t> slips(lcm, channels.slip,
                                                   [&](const kuupvo::slip_t& m) { state.add_slip(m, clock.now()); });
    ipc::MessageSubscription<bot_core::image_t> previews(lcm, "VO_PREVIEW", [&](const bot_core::image_t& m) {
        state.add_preview(m, clock.now());
    });

    std::atomic<bool> running{true};
    std::thread receiver([&] {
        while (running) lcm.handleTimeout(100);
    });
    std::thread signals([&] {
        int signal = 0;
        sigwait(&stop_signals, &signal);
        server.stop();
    });
    std::cout << "kuupvo-dashboard: http://" << options->host << ":" << *port << "/ (LCM " << url << ")" << std::endl;
    server.serve();
    running = false;
    receiver.join();
    // The signal thread ends with its signal; after another end of serve() it is sent one.
    pthread_kill(signals.native_handle(), SIGTERM);
    signals.join();
    return 0;
}
