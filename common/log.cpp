#include "common/log.hpp"

#include <atomic>
#include <cstdio>
#include <mutex>

namespace kuupvo::log {
namespace {
std::atomic<Level> g_level{Level::info};
std::mutex g_write_mutex;

const char* level_name(Level level) {
    switch (level) {
        case Level::debug: return "debug";
        case Level::info: return "info";
        case Level::warn: return "warn";
        case Level::error: return "error";
        case Level::off: break;
    }
    return "off";
}
}  // namespace

void set_level(Level level) { g_level.store(level); }
Level level() { return g_level.load(); }

bool parse_level(std::string_view name, Level& out) {
    for (Level l : {Level::debug, Level::info, Level::warn, Level::error, Level::off}) {
        if (name == level_name(l)) {
            out = l;
            return true;
        }
    }
    return false;
}

void write(Level lvl, std::string_view category, std::string_view message) {
    if (lvl < g_level.load() || lvl == Level::off) return;
    const std::lock_guard<std::mutex> lock(g_write_mutex);
    std::fprintf(stderr, "kuupvo %s [%.*s] %.*s\n", level_name(lvl), static_cast<int>(category.size()), category.data(),
                 static_cast<int>(message.size()), message.data());
}

bool Throttle::allow(double now_s, std::uint64_t& suppressed) {
    if (any_ && now_s - last_s_ < interval_s_) {
        ++suppressed_;
        return false;
    }
    suppressed = suppressed_;
    suppressed_ = 0;
    last_s_ = now_s;
    any_ = true;
    return true;
}

void Throttle::warn(double now_s, std::string_view category, std::string_view message) {
    std::uint64_t suppressed = 0;
    if (!allow(now_s, suppressed)) return;
    if (suppressed == 0) {
        log::warn(category, message);
    } else {
        log::warn(category, str(message, " (", suppressed, " similar messages suppressed)"));
    }
}

void Throttle::warn(std::string_view category, std::string_view message) {
    const auto now = std::chrono::steady_clock::now().time_since_epoch();
    warn(std::chrono::duration<double>(now).count(), category, message);
}

}  // namespace kuupvo::log
