#pragma once
// Config of the dataset replay sources (the "replay" block).
#include <array>

#include "common/config/schema.hpp"

namespace kuupvo::capture {

enum class ReplayFormat { automatic, kitti, euroc, tum, folder, video, synthetic };

inline constexpr std::array<config::Name<ReplayFormat>, 7> kReplayFormatNames{{
    {"auto", ReplayFormat::automatic},
    {"kitti", ReplayFormat::kitti},
    {"euroc", ReplayFormat::euroc},
    {"tum", ReplayFormat::tum},
    {"folder", ReplayFormat::folder},
    {"video", ReplayFormat::video},
    {"synthetic", ReplayFormat::synthetic},  ///< kuupvo-synth output: image_0/, times.txt, camera.json
}};

/// The "replay" block; each key's meaning, unit and range are in describe() below.
struct ReplayConfig {
    ReplayFormat format = ReplayFormat::automatic;
    double fps = 20.0;
    bool colour_to_grey = true;
};

template <class V>
void describe(V& v, ReplayConfig& c) {
    v.choice("format", c.format, kReplayFormatNames,
             config::Doc("layout of the replay path; `auto` detects it (`synthetic`: a kuupvo-synth output folder)"));
    v.field(
        "fps", c.fps, config::Range<double>{0.1, 1000.0},
        config::Doc("frame rate for layouts without timestamps (an image folder, a video without them)").unit("Hz"));
    v.field("colour_to_grey", c.colour_to_grey,
            config::Doc("convert colour images to grey on reading (the pipeline works on grey)"));
}

}  // namespace kuupvo::capture
