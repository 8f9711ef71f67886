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
/// features cover the whole image instead of crowding on its most textured part.
struct GridConfig {
    bool enabled = true;
    int cols = 8;           ///< cells across, 1..64
    int rows = 6;           ///< cells down, 1..64
    int max_per_cell = 0;   ///< features kept per cell, 0..100000; 0: max_features / (cols * rows), rounded up
    /// Detectors with a feature budget (orb, sift, klt's corners) are asked for this many times max_features, so
    /// that weakly textured cells still get candidates. 1..20
    double oversample = 10.0;
};

template <class V>
void describe(V& v, GridConfig& c) {
    v.field("enabled", c.enabled);
    v.field("cols", c.cols, config::Range<int>{1, 64});
    v.field("rows", c.rows, config::Range<int>{1, 64});
    v.field("max_per_cell", c.max_per_cell, config::Range<int>{0, 100000});
    v.field("oversample", c.oversample, config::Range<double>{1.0, 20.0});
}

struct OrbConfig {
    double scale_factor = 1.2;  ///< pyramid scale between levels, 1.01..4
    int n_levels = 8;           ///< pyramid levels, 1..16
    /// Border without features [px], also the descriptor patch size, 8..200: the orientation's disc is read in
    /// chunks of eight columns, none of them wider than the disc.
    int edge_threshold = 31;
    int fast_threshold = 20;    ///< FAST intensity threshold [grey levels], 1..255
};

template <class V>
void describe(V& v, OrbConfig& c) {
    v.field("scale_factor", c.scale_factor, config::Range<double>{1.01, 4.0});
    v.field("n_levels", c.n_levels, config::Range<int>{1, 16});
    v.field("edge_threshold", c.edge_threshold, config::Range<int>{8, 200});
    v.field("fast_threshold", c.fast_threshold, config::Range<int>{1, 255});
}

struct SiftConfig {
    int n_octave_layers = 3;         ///< layers per octave, 1..10
    double contrast_threshold = 0.04;  ///< weakest difference-of-Gaussians response kept, 0..1
    double edge_threshold = 10;      ///< largest principal-curvature ratio kept (edge rejection), 1..100
    double sigma = 1.6;              ///< blur of the first octave [px], 0.1..10
};

template <class V>
void describe(V& v, SiftConfig& c) {
    v.field("n_octave_layers", c.n_octave_layers, config::Range<int>{1, 10});
    v.field("contrast_threshold", c.contrast_threshold, config::Range<double>{0.0, 1.0});
    v.field("edge_threshold", c.edge_threshold, config::Range<double>{1.0, 100.0});
    v.field("sigma", c.sigma, config::Range<double>{0.1, 10.0});
}

struct AkazeConfig {
    double threshold = 0.0005;  ///< weakest detector response kept, 1e-6..1
    int n_octaves = 4;          ///< 1..8
    int n_octave_layers = 4;    ///< 1..8
};

template <class V>
void describe(V& v, AkazeConfig& c) {
    v.field("threshold", c.threshold, config::Range<double>{1e-6, 1.0});
    v.field("n_octaves", c.n_octaves, config::Range<int>{1, 8});
    v.field("n_octave_layers", c.n_octave_layers, config::Range<int>{1, 8});
}

struct BriskConfig {
    int threshold = 30;          ///< AGAST intensity threshold [grey levels], 1..255
    int octaves = 3;             ///< 0..8
    double pattern_scale = 1.0;  ///< scale of the sampling pattern, 0.1..10
};

template <class V>
void describe(V& v, BriskConfig& c) {
    v.field("threshold", c.threshold, config::Range<int>{1, 255});
    v.field("octaves", c.octaves, config::Range<int>{0, 8});
    v.field("pattern_scale", c.pattern_scale, config::Range<double>{0.1, 10.0});
}

enum class CornerType { fast, shi_tomasi };

inline constexpr std::array<config::Name<CornerType>, 2> kCornerNames{{
    {"fast", CornerType::fast},
    {"shi_tomasi", CornerType::shi_tomasi},
}};

/// The KLT front-end: corners tracked with pyramidal Lucas-Kanade, checked by tracking them back.
struct KltConfig {
    CornerType corners = CornerType::fast;
    int fast_threshold = 20;            ///< FAST intensity threshold [grey levels], 1..255
    double quality_level = 0.01;        ///< Shi-Tomasi: weakest corner kept, relative to the strongest, 1e-6..1
    double min_distance_px = 7;         ///< Shi-Tomasi: closest two corners may be [px], 0..1000
    // An 11 px window over 4 levels reaches farther (about 5 * 2^4 = 80 px) than 15 px over 3 (56 px) and costs about
    // half; iterations past 10, or steps below 0.03 px, moved no pose on KITTI or the rendered drives.
    int window_px = 11;                 ///< Lucas-Kanade window side [px], odd, 5..101
    int pyramid_levels = 4;             ///< pyramid levels above the image, 0..8
    int max_iterations = 10;            ///< Lucas-Kanade iterations per level, 1..1000
    double epsilon = 0.03;              ///< Lucas-Kanade stops when a step is below this [px], 1e-6..10
    /// A point tracked back must land this close to its start [px], 0..100; 0 skips the backward pass (faster,
    /// but only Lucas-Kanade's own status then rejects lost points).
    double forward_backward_px = 1.0;
    /// Pyramid levels of the search from a predicted pixel, 0..8 (at most pyramid_levels). Near its answer a search
    /// needs no coarse levels, which cost as much as the fine one; a point it loses is searched again from its start
    /// through every level.
    int guided_pyramid_levels = 1;
    /// Lucas-Kanade window side of the search from a predicted pixel and of the backward check [px], odd, 5..101, at
    /// most window_px. Both start next to their answer, where a small window finds it as well as a large one, and
    /// the cost grows with the window's area (9 against 15 px: a third). The search from a point's start keeps
    /// window_px: it must tell its feature apart over a long way.
    int guided_window_px = 9;
    /// Pyramid levels of the backward check of the search from a point's start, 0..8. The check starts at the
    /// point's start, where a consistent track lands; a track that slid off its feature drifts away from there, and
    /// a coarse level lets it drift far enough to show (level 0 alone passed more wrong tracks at KITTI's motion:
    /// 92 % epipolar inliers against 94.5 %).
    int backward_pyramid_levels = 1;
    /// Pyramid levels of the backward check of the search from a predicted pixel, 0..8. That check starts as far
    /// from its answer as the forward search began from where it ended (the guess's error, reversed), so a search
    /// that slid onto another feature, as at the start of a fast turn, is not passed by a check begun at the right
    /// answer. The image's own level (0) cut the flow's instructions by a quarter against 1 (KITTI, fisheye
    /// figure8, pinhole square under the ceiling light; callgrind), with the same ATE.
    int guided_backward_pyramid_levels = 0;
    double min_eigen_threshold = 1e-4;  ///< weakest gradient structure tracked (cv::calcOpticalFlowPyrLK), 1e-8..1
};

template <class V>
void describe(V& v, KltConfig& c) {
    v.choice("corners", c.corners, kCornerNames);
    v.field("fast_threshold", c.fast_threshold, config::Range<int>{1, 255});
    v.field("quality_level", c.quality_level, config::Range<double>{1e-6, 1.0});
    v.field("min_distance_px", c.min_distance_px, config::Range<double>{0.0, 1000.0});
    v.field("window_px", c.window_px, config::Range<int>{5, 101});
    v.check(c.window_px % 2 == 1, "window_px", "must be odd");
    v.field("pyramid_levels", c.pyramid_levels, config::Range<int>{0, 8});
    v.field("max_iterations", c.max_iterations, config::Range<int>{1, 1000});
    v.field("epsilon", c.epsilon, config::Range<double>{1e-6, 10.0});
    v.field("forward_backward_px", c.forward_backward_px, config::Range<double>{0.0, 100.0});
    v.field("guided_pyramid_levels", c.guided_pyramid_levels, config::Range<int>{0, 8});
    v.field("guided_window_px", c.guided_window_px, config::Range<int>{5, 101});
    v.check(c.guided_window_px % 2 == 1, "guided_window_px", "must be odd");
    v.check(c.guided_window_px <= c.window_px, "guided_window_px", "must be at most window_px");
    v.field("backward_pyramid_levels", c.backward_pyramid_levels, config::Range<int>{0, 8});
    v.field("guided_backward_pyramid_levels", c.guided_backward_pyramid_levels, config::Range<int>{0, 8});
    v.field("min_eigen_threshold", c.min_eigen_threshold, config::Range<double>{1e-8, 1.0});
}

/// SURF (only in builds whose OpenCV has xfeatures2d with the nonfree algorithms).
struct SurfConfig {
    double hessian_threshold = 400;  ///< weakest Hessian response kept, 1..100000
    int n_octaves = 4;               ///< 1..8
    int n_octave_layers = 3;         ///< 1..8
    bool extended = false;           ///< 128-element descriptors instead of 64
};

template <class V>
void describe(V& v, SurfConfig& c) {
    v.field("hessian_threshold", c.hessian_threshold, config::Range<double>{1.0, 100000.0});
    v.field("n_octaves", c.n_octaves, config::Range<int>{1, 8});
    v.field("n_octave_layers", c.n_octave_layers, config::Range<int>{1, 8});
    v.field("extended", c.extended);
}

struct FeaturesConfig {
    /// klt by default: on the rover's slow drives its flowed tracks live longest (measured on kuupvo-synth).
    FrontEndType type = FrontEndType::klt;
    int max_features = 1500;  ///< most features kept per frame, 1..100000
    GridConfig grid;
    OrbConfig orb;            ///< also used by cuda_orb
    SiftConfig sift;
    AkazeConfig akaze;
    BriskConfig brisk;
    KltConfig klt;
    SurfConfig surf;
};

template <class V>
void describe(V& v, FeaturesConfig& c) {
    v.choice("type", c.type, kFrontEndNames);
    v.field("max_features", c.max_features, config::Range<int>{1, 100000});
    v.section("grid", c.grid);
    v.section("orb", c.orb);
    v.section("sift", c.sift);
    v.section("akaze", c.akaze);
    v.section("brisk", c.brisk);
    v.section("klt", c.klt);
    v.section("surf", c.surf);
}

}  // namespace kuupvo::vo
