#include "mvf/recon/depth_estimator.h"

#include "mvf/util/registry_json.h"

namespace mvf {

namespace {

// The coarse-to-fine plane sweep of plane_sweep.h.
class PlaneSweepEstimator final : public DepthEstimator {
 public:
  explicit PlaneSweepEstimator(const PlaneSweepOptions& options) : options_(options) {}
  std::string Name() const override { return "plane_sweep"; }
  int NumLevels() const override { return static_cast<int>(options_.num_hypotheses.size()); }
  DepthMap Estimate(const StereoView& reference, const std::vector<const StereoView*>& sources, double min_depth,
                    double max_depth, const std::optional<Eigen::Vector4d>& table_plane) const override {
    return EstimateDepthMap(reference, sources, min_depth, max_depth, options_, table_plane);
  }
  DepthMap RefineGeometric(const StereoView& reference, const std::vector<const StereoView*>& sources,
                           const cv::Mat& first_depth, const std::vector<DepthNeighbour>& neighbours, double min_depth,
                           double max_depth, const std::optional<Eigen::Vector4d>& table_plane) const override {
    return RefineDepthMapGeometric(reference, sources, first_depth, neighbours, min_depth, max_depth, options_,
                                   table_plane);
  }

 private:
  PlaneSweepOptions options_;
};

}  // namespace

DepthEstimatorRegistry& DepthEstimators() {
  static DepthEstimatorRegistry registry = [] {
    DepthEstimatorRegistry estimators("depth estimator");
    // One line per built-in estimator.
    AddBackend<PlaneSweepOptions>(&estimators, "plane_sweep",
                                  "coarse-to-fine cascade plane sweep, NCC over the best source views",
                                  {[](const PlaneSweepOptions& o) -> std::unique_ptr<DepthEstimator> {
                                    return std::make_unique<PlaneSweepEstimator>(o);
                                  }});
    return estimators;
  }();
  return registry;
}

}  // namespace mvf
