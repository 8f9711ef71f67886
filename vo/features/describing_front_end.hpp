#pragma once
// The shape most describing front-ends share: an OpenCV detector-descriptor whose keypoints are bucketed over the
// image grid. The variants (brisk_front_end.cpp, ...) only build their cv::Feature2D and say when to describe.
// ORB finds its own corners (orb_front_end.cpp).
#include <string>
#include <utility>
#include <vector>

#include <opencv2/features2d.hpp>

#include "vo/features/features.hpp"
#include "vo/features/features_config.hpp"

namespace kuupvo::vo {

enum class DescribeWhen {
    /// Detect, bucket, then describe the kept keypoints only: for detectors whose description costs more per
    /// keypoint than rebuilding their scale space does.
    after_bucketing,
    /// Detect and describe every candidate in one pass, then keep the bucketed rows: for detectors whose scale
    /// space is the expensive part (AKAZE's nonlinear diffusion).
    in_one_pass,
};

class DescribingFrontEnd : public FeatureFrontEnd {
public:
    DescribingFrontEnd(std::string name, cv::Ptr<cv::Feature2D> feature2d, DescribeWhen when, const GridConfig& grid,
                       int max_features)
        : name_(std::move(name)),
          feature2d_(std::move(feature2d)),
          when_(when),
          grid_(grid),
          max_features_(max_features) {}

    std::string_view name() const override { return name_; }
    Status detect(const cv::Mat& image, const cv::Mat& mask, Features& out) override;
    void set_max_features(int max_features) override { max_features_ = max_features; }

private:
    std::string name_;
    cv::Ptr<cv::Feature2D> feature2d_;
    DescribeWhen when_;
    GridConfig grid_;
    int max_features_;
    // Buffers reused from frame to frame.
    std::vector<cv::KeyPoint> candidates_;
    cv::Mat candidate_descriptors_;
    std::vector<int> kept_;
};

}  // namespace kuupvo::vo
