#include "daemon/config_reload.hpp"

namespace kuupvo::daemon {

namespace {
void collect_changes(const nlohmann::ordered_json& running, const nlohmann::ordered_json& reloaded,
                     const std::string& prefix, ConfigChanges& out) {
    for (const auto& [key, value] : running.items()) {
        const std::string path = prefix.empty() ? key : prefix + "." + key;
        const auto other = reloaded.find(key);
        if (value.is_object() && other != reloaded.end() && other->is_object()) {
            collect_changes(value, *other, path, out);
        } else if (other == reloaded.end() || *other != value) {
            (applies_live(path) ? out.live : out.need_restart).push_back(path);
        }
    }
}
}  // namespace

bool applies_live(const std::string& key_path) {
    return key_path == "log.level" || key_path.rfind("loop.", 0) == 0 || key_path == "lcm.status_hz";
}

ConfigChanges compare_configs(const KuupvodConfig& running, const KuupvodConfig& reloaded) {
    ConfigChanges changes;
    collect_changes(config_to_json(running), config_to_json(reloaded), "", changes);
    return changes;
}

KuupvodConfig with_live_part(KuupvodConfig running, const KuupvodConfig& reloaded) {
    running.log = reloaded.log;
    running.loop = reloaded.loop;
    running.lcm.status_hz = reloaded.lcm.status_hz;
    return running;
}

}  // namespace kuupvo::daemon
