// ORB on the GPU (cv::cuda::ORB), for targets whose OpenCV was built with CUDA (e.g. a Jetson's JetPack OpenCV).
// Same parameters as orb; its detections are bucketed after the GPU has described them all.
#include <kuupvo/build_features.hpp>

#include "vo/features/front_end_factory.hpp"

#if KUUPVO_HAVE_OPENCV_CUDA
#include <opencv2/core/cuda.hpp>
#include <opencv2/cudafeatures2d.hpp>

#include "vo/features/grid_bucketing.hpp"
#endif

namespace kuupvo::vo {

#if KUUPVO_HAVE_OPENCV_CUDA
namespace {

class CudaOrbFrontEnd final : public FeatureFrontEnd {
public:
    CudaOrbFrontEnd(cv::Ptr<cv::cuda::ORB> orb, const FeaturesConfig& config)
        : orb_(std::move(orb)), grid_(config.grid), max_features_(config.max_features) {}

    std::string_view name() const override { return "cuda_orb"; }
    void set_max_features(int max_features) override { max_features_ = max_features; }

    Status detect(const cv::Mat& image, const cv::Mat& mask, Features& out) override {
        if (auto ok = check_detect_input("cuda_orb", image, mask); !ok) return ok;
        try {
            image_.upload(image);
            if (!mask.empty()) mask_.upload(mask);
            orb_->detectAndCompute(image_, mask.empty() ? cv::cuda::GpuMat() : mask_, candidates_, descriptors_);
            descriptors_.download(candidate_descriptors_);
        } catch (const cv::Exception& e) {
            return make_error(std::string("cuda_orb: OpenCV failed: ") + e.what());
        }
        bucket_indices(candidates_, image.size(), grid_, max_features_, kept_);
        out.keypoints.clear();
        out.descriptors.create(static_cast<int>(kept_.size()), candidate_descriptors_.cols, CV_8U);
        for (std::size_t row = 0; row < kept_.size(); ++row) {
            out.keypoints.push_back(candidates_[static_cast<std::size_t>(kept_[row])]);
            candidate_descriptors_.row(kept_[row]).copyTo(out.descriptors.row(static_cast<int>(row)));
        }
        out.binary = true;
        return {};
    }

private:
    cv::Ptr<cv::cuda::ORB> orb_;
    GridConfig grid_;
    int max_features_;
    cv::cuda::GpuMat image_, mask_, descriptors_;
    std::vector<cv::KeyPoint> candidates_;
    cv::Mat candidate_descriptors_;
    std::vector<int> kept_;
};

}  // namespace
#endif

Result<std::unique_ptr<FeatureFrontEnd>> make_cuda_orb_front_end(const FeaturesConfig& config) {
#if KUUPVO_HAVE_OPENCV_CUDA
    if (cv::cuda::getCudaEnabledDeviceCount() <= 0)
        return make_error("vo.features.type: cuda_orb finds no CUDA device; choose orb, or check the GPU driver");
    const OrbConfig& c = config.orb;
    try {
        auto orb = cv::cuda::ORB::create(detector_budget(config.grid, config.max_features),
                                         static_cast<float>(c.scale_factor), c.n_levels, c.edge_threshold,
                                         /*firstLevel=*/0, /*WTA_K=*/2, cv::ORB::HARRIS_SCORE,
                                         /*patchSize=*/c.edge_threshold, c.fast_threshold);
        return std::unique_ptr<FeatureFrontEnd>(std::make_unique<CudaOrbFrontEnd>(orb, config));
    } catch (const cv::Exception& e) {
        return make_error(std::string("vo.features.type: cuda_orb could not start: ") + e.what());
    }
#else
    (void)config;
    return make_error(std::string("vo.features.type: cuda_orb needs OpenCV's CUDA modules (cudafeatures2d), which "
                                  "this build's OpenCV (") +
                      KUUPVO_OPENCV_VERSION +
                      ") lacks; use an OpenCV built with CUDA (e.g. JetPack's on the Jetson) and rebuild kuupvo "
                      "(make clean && make), or choose orb");
#endif
}

}  // namespace kuupvo::vo
