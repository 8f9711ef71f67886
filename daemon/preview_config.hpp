#pragma once
// The "preview" block: kuupvod's annotated preview on LCM (daemon/annotation_worker.hpp draws and sends it).
#include <string>

#include "common/config/schema.hpp"

namespace kuupvo::daemon {

struct PreviewConfig {
    bool enabled = true;
    std::string channel = "VO_PREVIEW";
    double rate_hz = 2.0;
    int width = 640;
    int jpeg_quality = 75;
};

template <class V>
void describe(V& v, PreviewConfig& c) {
    v.field("enabled", c.enabled,
            config::Doc("publish the annotated preview (needs `lcm.enabled`); replay benchmarks turn it off"));
    v.field("channel", c.channel, config::Doc("channel of the `bot_core.image_t` JPEG frames"));
    v.check(!c.channel.empty() && c.channel.size() <= 63, "channel", "must be 1 to 63 characters");
    v.field("rate_hz", c.rate_hz, config::Range<double>{0.1, 30.0},
            config::Doc("previews per second at most; a frame due while the last one is still drawn is dropped "
                        "(`previews_dropped` in VO_STATUS)")
                .unit("Hz"));
    v.field("width", c.width, config::Range<int>{64, 4096},
            config::Doc("width of the preview image, the frame scaled to it with its text strip below").unit("px"));
    v.field("jpeg_quality", c.jpeg_quality, config::Range<int>{1, 100},
            config::Doc("JPEG quality: 75 keeps a 640 px preview near 40 kB"));
}

}  // namespace kuupvo::daemon
