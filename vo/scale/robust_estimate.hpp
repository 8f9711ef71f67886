#pragma once
// One source's scale over the keyframe window: the mean of the measurements that lie within a few median absolute
// deviations of their median, with its relative uncertainty.
#include <vector>

namespace kuupvo::vo {

struct RobustEstimate {
    double value = 0;
    double relative_sigma = 0;  ///< 1-sigma uncertainty of value, relative to it
    int inliers = 0;
    int outliers = 0;
};

/// `outlier_mads`: the rejection threshold in (1.4826-scaled) median absolute deviations, never tighter than
/// `floor` relative to the median; `floor` is also the least relative uncertainty reported. Empty input gives
/// 0 inliers.
RobustEstimate robust_estimate(std::vector<double> values, double outlier_mads, double floor);

}  // namespace kuupvo::vo
