#pragma once
// vo::VisualOdometry: the one implementation of vo::Pipeline. It owns every stage that does not depend on how
// frames are associated: preprocessing, the stage times, the error exits, the motion history, the map, the two-view
// initialisation, PnP and the rotation-only path, the keyframe decision (vo/keyframe/), the bundle adjustment's
// scheduling, firewall resets, the load level and the metric scale (vo/scale/). An Association
// (vo/odometry/association.hpp) supplies what differs between keyframe matching and feature tracks.
//
// Until the map initialises, the orientation is estimated against the initialisation's reference frame, which a
// turn in place renews; the world frame stays the first frame's. A firewall reset drops the map and initialises
// again from the last good pose, at the recent speed as the scale.
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "common/clock.hpp"
#include "vo/features/features.hpp"
#include "vo/keyframe/keyframe_policy.hpp"
#include "vo/map/map.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/motion/pnp_estimator.hpp"
#include "vo/motion/rotation_estimator.hpp"
#include "vo/motion/two_view_initializer.hpp"
#include "vo/odometry/association.hpp"
#include "vo/odometry/motion_history.hpp"
#include "vo/pipeline.hpp"
#include "vo/preprocess/preprocessor.hpp"
#include "vo/scale/scale_estimator.hpp"

namespace kuupvo::vo {

class VisualOdometry final : public Pipeline {
public:
    /// The parts are checked by Pipeline::create; `clock` must outlive the pipeline.
    VisualOdometry(const PipelineConfig& config, Preprocessor preprocessor, std::unique_ptr<FeatureFrontEnd> front_end,
                   DescriptorMatcher matcher, Clock& clock);

    const Odometry& process(const Frame& frame) override;
    bool add_wheel(const WheelOdometrySample& sample) override;
    void defer_map_refinement(bool deferred) override { defer_map_refinement_ = deferred; }
    Result<bool> refine_map() override;
    void reset() override { firewall_reset(); }
    void set_load_level(int level, int max_level) override;
    const std::string& last_error() const override { return error_; }

private:
    /// The VO's own result for the frame (VO units), with its stage times but the total.
    void estimate(const Frame& frame);
    void start_initialisation();
    void try_initialise();
    /// Before the map: this frame's orientation from its pairs with the initialisation's reference, its position
    /// the reference's (state orientation_only). False, and no pose, when the pairs show no rotation.
    bool estimate_orientation(const BearingPairs& pairs);
    void track(const Pose& predicted_T_w_c);
    /// Whether PnP or the rotation-only path gave the frame a pose.
    bool estimate_pose(const Pose& predicted_T_w_c);
    void decide_keyframe(bool tracked);
    /// The window's bundle adjustment: true when it ran, an error when it failed (the map then stays as it was).
    Result<bool> adjust_window();
    /// The owed keyframe's adjustment and what follows from it; refine_map() is this, timed.
    Result<bool> refine();
    void accept_pose(const Pose& T_w_c);
    void firewall_reset();
    double elapsed_ms(std::int64_t& since) const;

    PipelineConfig config_;
    Clock& clock_;
    Preprocessor preprocessor_;
    CameraModel camera_;
    double focal_px_;
    std::unique_ptr<FeatureFrontEnd> front_end_;
    DescriptorMatcher matcher_;
    TwoViewInitializer initializer_;
    PnpEstimator pnp_;
    RotationEstimator rotation_;
    Map map_;
    MotionHistory motion_;
    std::unique_ptr<Association> association_;
    AssociationRules rules_;
    KeyframePolicy policy_;
    std::optional<ScaleEstimator> scale_;  ///< vo.scale.enabled

    int max_features_;
    cv::Mat image_;
    bool first_frame_ = true;
    bool map_ready_ = false;
    /// The reference frame of the next initialisation: its pose and sequence, once one is chosen.
    struct InitialisationReference {
        Pose T_w_c;
        std::uint64_t sequence = 0;
    };
    std::optional<InitialisationReference> init_reference_;
    std::uint64_t sequence_ = 0;  ///< of the frame in work
    TwoViewResult two_view_;
    RotationEstimate init_rotation_;
    PnpResult pnp_result_;
    std::uint32_t resets_ = 0;
    bool defer_map_refinement_ = false;
    std::optional<KeyframeId> unadjusted_keyframe_;  ///< the keyframe whose bundle adjustment refine_map() owes
    Odometry odometry_;
    std::string error_;
};

}  // namespace kuupvo::vo
