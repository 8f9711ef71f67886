#include "daemon/kuupvod_config.hpp"

#include "common/config/json_visitors.hpp"

namespace kuupvo::daemon {

namespace {
// Keys that moved, refused with a message naming the new key rather than read with a warning: kuupvod runs
// unattended, where a warning goes unseen and a config would go on depending on a name that will be dropped, while
// the error stops it at start, before it opens any device, with the fix in one line.
constexpr config::MovedKey kMovedKeys[] = {
    {"vo.tracking.keyframe_below_inliers", "vo.keyframe.below_inliers"},
    {"vo.tracking.keyframe_below_peak_share", "vo.keyframe.below_peak_share"},
};
}  // namespace

Result<KuupvodConfig> config_from_json(const nlohmann::json& document) {
    return config::read(document, KuupvodConfig{}, "", kMovedKeys);
}

Result<KuupvodConfig> load_config(const std::string& file) {
    if (file.empty()) return KuupvodConfig{};
    auto document = config::parse_file(file);
    if (!document) return document.error();
    auto config = config_from_json(*document);
    if (!config) return make_error(file + ": invalid config:\n" + config.message());
    return config;
}

nlohmann::ordered_json config_to_json(const KuupvodConfig& config) { return config::write(config); }

}  // namespace kuupvo::daemon
