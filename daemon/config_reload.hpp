#pragma once
// SIGHUP: what a reloaded config changes, and which of it a running kuupvod can apply. The log level, the loop
// block (budget, load shedding) and the status rate change live; anything else (camera, capture, replay, the frame
// ring, the VO, the LCM URL and channels) is fixed once the source, the pipeline and LCM are open, and needs a
// restart.
#include <string>
#include <vector>

#include "daemon/kuupvod_config.hpp"

namespace kuupvo::daemon {

struct ConfigChanges {
    std::vector<std::string> live;          ///< changed key paths the daemon applies now
    std::vector<std::string> need_restart;  ///< changed key paths that take effect at the next start
    bool empty() const { return live.empty() && need_restart.empty(); }
};

/// Every key path whose value differs, in config order.
ConfigChanges compare_configs(const KuupvodConfig& running, const KuupvodConfig& reloaded);

/// Whether a running daemon applies a change of `key_path` (e.g. "loop.budget_ms").
bool applies_live(const std::string& key_path);

/// `running` with the live part of `reloaded` (log, loop, lcm.status_hz) taken over.
KuupvodConfig with_live_part(KuupvodConfig running, const KuupvodConfig& reloaded);

}  // namespace kuupvo::daemon
