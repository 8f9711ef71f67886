#include "vo/scale/robust_estimate.hpp"

#include <algorithm>
#include <cmath>

#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

RobustEstimate robust_estimate(std::vector<double> values, double outlier_mads, double floor) {
    RobustEstimate estimate;
    if (values.empty()) return estimate;
    std::vector<double> work = values;
    const double median = median_in_place(work);
    std::vector<double> deviations(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) deviations[i] = std::abs(values[i] - median);
    const double sigma = 1.4826 * median_in_place(deviations);
    const double threshold = outlier_mads * std::max(sigma, floor * std::abs(median));
    double sum = 0, sum_squares = 0;
    for (double v : values) {
        if (std::abs(v - median) > threshold) {
            ++estimate.outliers;
            continue;
        }
        ++estimate.inliers;
        sum += v;
        sum_squares += v * v;
    }
    const double n = static_cast<double>(estimate.inliers);
    estimate.value = sum / n;
    const double variance = n > 1 ? std::max(0.0, (sum_squares - sum * sum / n) / (n - 1)) : 0.0;
    const double standard_error = std::sqrt(variance / n);
    estimate.relative_sigma = std::max(floor, estimate.value != 0 ? standard_error / std::abs(estimate.value) : 1.0);
    return estimate;
}

}  // namespace kuupvo::vo
