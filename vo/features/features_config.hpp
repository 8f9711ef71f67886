#pragma once
// Config of the feature front-ends: the "vo.features" block.
#include <array>

#include "common/config/schema.hpp"

namespace kuupvo::vo {

enum class FrontEndType { orb, sift, akaze, brisk, klt, surf, cuda_orb };

inline constexpr std::array<config::Name<FrontEndType>, 7> kFrontEndNames{{
    {"orb", FrontEndType::orb},
    {"sift", FrontEndType::sift},
    {"akaze", FrontEndType::akaze},
    {"brisk", FrontEndType::brisk},
    {"klt", FrontEndType::klt},
    {"surf", FrontEndType::surf},
    {"cuda_orb", FrontEndType::cuda_orb},
}};

/// Bucketing: the image is cut into cols x rows cells and each cell keeps only its strongest features, so that
/// features cover the whole image instead of crowding on its most textured part. Each key's meaning and range are
/// in describe() below, as for every struct of this file.
struct GridConfig {
    bool enabled = true;
    int cols = 8;
    int rows = 6;
    int max_per_cell = 0;
    double oversample = 10.0;
};

template <class V>
void describe(V& v, GridConfig& c) {
    v.field("enabled", c.enabled,
            config::Doc("bucket features into a grid, each cell keeping only its strongest, so that they cover the "
                        "whole image instead of crowding on its most textured part"));
    v.field("cols", c.cols, config::Range<int>{1, 64}, config::Doc("grid cells across"));
    v.field("rows", c.rows, config::Range<int>{1, 64}, config::Doc("grid cells down"));
    v.field("max_per_cell", c.max_per_cell, config::Range<int>{0, 100000},
            config::Doc("features kept per cell; 0: max_features / (cols * rows), rounded up. For `klt` the cap "
                        "counts the tracks a cell already holds: new corners go to the cells that lost theirs, and a "
                        "cell without texture leaves its share unused"));
    v.field("oversample", c.oversample, config::Range<double>{1.0, 20.0},
            config::Doc("detectors with a feature budget (orb, sift, klt's corners) are asked for this many times "
                        "max_features before bucketing, so that weakly textured cells still get candidates"));
}

struct OrbConfig {
    double scale_factor = 1.2;
    int n_levels = 8;
    int edge_threshold = 31;
    int fast_threshold = 20;
};

template <class V>
void describe(V& v, OrbConfig& c) {
    v.field("scale_factor", c.scale_factor, config::Range<double>{1.01, 4.0},
            config::Doc("pyramid scale between levels"));
    v.field("n_levels", c.n_levels, config::Range<int>{1, 16}, config::Doc("pyramid levels"));
    // 8 at least: the orientation's disc is read in chunks of eight columns, none of them wider than the disc.
    v.field("edge_threshold", c.edge_threshold, config::Range<int>{8, 200},
            config::Doc("border without features; also the descriptor patch size").unit("px"));
    v.field("fast_threshold", c.fast_threshold, config::Range<int>{1, 255},
            config::Doc("FAST threshold").unit("grey levels"));
}

struct SiftConfig {
    int n_octave_layers = 3;
    double contrast_threshold = 0.04;
    double edge_threshold = 10;
    double sigma = 1.6;
};

template <class V>
void describe(V& v, SiftConfig& c) {
    v.field("n_octave_layers", c.n_octave_layers, config::Range<int>{1, 10}, config::Doc("layers per octave"));
    v.field("contrast_threshold", c.contrast_threshold, config::Range<double>{0.0, 1.0},
            config::Doc("weakest difference-of-Gaussians response kept"));
    v.field("edge_threshold", c.edge_threshold, config::Range<double>{1.0, 100.0},
            config::Doc("largest principal-curvature ratio kept (edge rejection)"));
    v.field("sigma", c.sigma, config::Range<double>{0.1, 10.0}, config::Doc("blur of the first octave").unit("px"));
}

struct AkazeConfig {
    double threshold = 0.0005;
    int n_octaves = 4;
    int n_octave_layers = 4;
};

template <class V>
void describe(V& v, AkazeConfig& c) {
    v.field("threshold", c.threshold, config::Range<double>{1e-6, 1.0}, config::Doc("weakest detector response kept"));
    v.field("n_octaves", c.n_octaves, config::Range<int>{1, 8}, config::Doc("octaves"));
    v.field("n_octave_layers", c.n_octave_layers, config::Range<int>{1, 8}, config::Doc("layers per octave"));
}

struct BriskConfig {
    int threshold = 30;
    int octaves = 3;
    double pattern_scale = 1.0;
};

template <class V>
void describe(V& v, BriskConfig& c) {
    v.field("threshold", c.threshold, config::Range<int>{1, 255}, config::Doc("AGAST threshold").unit("grey levels"));
    v.field("octaves", c.octaves, config::Range<int>{0, 8}, config::Doc("octaves"));
    v.field("pattern_scale", c.pattern_scale, config::Range<double>{0.1, 10.0},
            config::Doc("scale of the sampling pattern"));
}

enum class CornerType { fast, shi_tomasi };

inline constexpr std::array<config::Name<CornerType>, 2> kCornerNames{{
    {"fast", CornerType::fast},
    {"shi_tomasi", CornerType::shi_tomasi},
}};

/// The KLT front-end: corners tracked with pyramidal Lucas-Kanade, checked by tracking them back.
struct KltConfig {
    CornerType corners = CornerType::fast;
    int fast_threshold = 20;
    double quality_level = 0.01;
    double min_distance_px = 7;
    int window_px = 11;
    int pyramid_levels = 4;
    int max_iterations = 10;
    double epsilon = 0.03;
    double forward_backward_px = 1.0;
    int guided_pyramid_levels = 1;
    int guided_window_px = 9;
    int backward_pyramid_levels = 1;
    int guided_backward_pyramid_levels = 0;
    double min_eigen_threshold = 1e-4;
};

template <class V>
void describe(V& v, KltConfig& c) {
    v.choice("corners", c.corners, kCornerNames,
             config::Doc("corner detector that replenishes the tracked points: FAST, or Shi-Tomasi's good features "
                         "to track"));
    v.field("fast_threshold", c.fast_threshold, config::Range<int>{1, 255},
            config::Doc("FAST threshold").unit("grey levels"));
    v.field("quality_level", c.quality_level, config::Range<double>{1e-6, 1.0},
            config::Doc("Shi-Tomasi: weakest corner kept, relative to the strongest"));
    v.field("min_distance_px", c.min_distance_px, config::Range<double>{0.0, 1000.0},
            config::Doc("Shi-Tomasi: closest two corners may be").unit("px"));
    v.field("window_px", c.window_px, config::Range<int>{5, 101},
            config::Doc("Lucas-Kanade window side of the search from a point's start; with `pyramid_levels` it sets "
                        "how far a point may move between frames, about window_px / 2 * 2^pyramid_levels (80 px for "
                        "11 px over 4 levels)")
                .unit("px"));
    v.check(c.window_px % 2 == 1, "window_px", "must be odd");
    v.field("pyramid_levels", c.pyramid_levels, config::Range<int>{0, 8},
            config::Doc("pyramid levels above the image"));
    v.field("max_iterations", c.max_iterations, config::Range<int>{1, 1000},
            config::Doc("Lucas-Kanade iterations per level"));
    v.field("epsilon", c.epsilon, config::Range<double>{1e-6, 10.0},
            config::Doc("Lucas-Kanade stops when a step is smaller").unit("px"));
    v.field("forward_backward_px", c.forward_backward_px, config::Range<double>{0.0, 100.0},
            config::Doc("a point tracked back must land this close to where it started; 0 skips the backward check "
                        "(faster, but only Lucas-Kanade's own status then rejects lost points)")
                .unit("px"));
    v.field("guided_pyramid_levels", c.guided_pyramid_levels, config::Range<int>{0, 8},
            config::Doc("pyramid levels (no more than `pyramid_levels`) of the search from a track's predicted pixel "
                        "(its map point through the predicted pose; else, when the last two frames were posed, the "
                        "inverse depth its last flow gives through the predicted step; else its last flow). Near its "
                        "answer a search needs no coarse levels, which cost as much as the fine one; a point it loses "
                        "is searched again from its start through every level"));
    v.field("guided_window_px", c.guided_window_px, config::Range<int>{5, 101},
            config::Doc("Lucas-Kanade window side of the search from a predicted pixel and of the backward check; "
                        "both start next to their answer, where a small window finds it as well, at a fraction of the "
                        "cost (the area). `window_px` is the window of the search from a point's start, which must "
                        "tell its feature apart over a long way")
                .unit("px"));
    v.check(c.guided_window_px % 2 == 1, "guided_window_px", "must be odd");
    v.check(c.guided_window_px <= c.window_px, "guided_window_px", "must be at most window_px");
    v.field("backward_pyramid_levels", c.backward_pyramid_levels, config::Range<int>{0, 8},
            config::Doc("pyramid levels (no more than `pyramid_levels`) of the backward check of the search from a "
                        "point's start; the check starts at the point's start, where a consistent track lands, and a "
                        "coarse level lets a track that slid off its feature drift far enough away to be rejected "
                        "(level 0 alone passed more wrong tracks at KITTI's motion)")
                .tuned_on("kitti-mini-straight"));
    v.field("guided_backward_pyramid_levels", c.guided_backward_pyramid_levels, config::Range<int>{0, 8},
            config::Doc("pyramid levels (no more than `pyramid_levels`) of the backward check of the search from a "
                        "predicted pixel; that check starts as far from its answer as the forward search began from "
                        "its end (the guess's error reversed), so a search that slid onto another feature, as when a "
                        "fast turn starts, fails it; the image's own level (0) is the cheapest and served as well"));
    v.field("min_eigen_threshold", c.min_eigen_threshold, config::Range<double>{1e-8, 1.0},
            config::Doc("weakest gradient structure tracked (cv::calcOpticalFlowPyrLK's minEigThreshold)"));
}

/// SURF (only in builds whose OpenCV has xfeatures2d with the nonfree algorithms).
struct SurfConfig {
    double hessian_threshold = 400;
    int n_octaves = 4;
    int n_octave_layers = 3;
    bool extended = false;
};

template <class V>
void describe(V& v, SurfConfig& c) {
    v.field("hessian_threshold", c.hessian_threshold, config::Range<double>{1.0, 100000.0},
            config::Doc("weakest Hessian response kept"));
    v.field("n_octaves", c.n_octaves, config::Range<int>{1, 8}, config::Doc("octaves"));
    v.field("n_octave_layers", c.n_octave_layers, config::Range<int>{1, 8}, config::Doc("layers per octave"));
    v.field("extended", c.extended, config::Doc("128-element descriptors instead of 64"));
}

/// The "vo.features" block.
struct FeaturesConfig {
    FrontEndType type = FrontEndType::klt;
    int max_features = 1500;
    GridConfig grid;
    OrbConfig orb;
    SiftConfig sift;
    AkazeConfig akaze;
    BriskConfig brisk;
    KltConfig klt;
    SurfConfig surf;
};

template <class V>
void describe(V& v, FeaturesConfig& c) {
    v.choice("type", c.type, kFrontEndNames,
             config::Doc("feature front-end. `klt` tracks FAST or Shi-Tomasi corners with pyramidal Lucas-Kanade; "
                         "the others detect and describe afresh in every frame. `surf` needs an OpenCV with "
                         "xfeatures2d (nonfree), `cuda_orb` one built with CUDA: with Debian's OpenCV both fail at "
                         "start with a message saying so. Default `klt`: its flowed tracks lived longest on the "
                         "rover's slow drives (`config/kitti.json` uses `orb`)")
                 .tuned_on("kuupvo-synth drives"));
    v.field("max_features", c.max_features, config::Range<int>{1, 100000}, config::Doc("most features kept per frame"));
    v.section("grid", c.grid);
    v.section("orb", c.orb);
    v.section("sift", c.sift);
    v.section("akaze", c.akaze);
    v.section("brisk", c.brisk);
    v.section("klt", c.klt);
    v.section("surf", c.surf);
}

}  // namespace kuupvo::vo
