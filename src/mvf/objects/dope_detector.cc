#include "mvf/objects/dope_detector.h"

#include <algorithm>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "mvf/objects/dope_network.h"
#include "mvf/util/check.h"

namespace mvf {

namespace {

class DopeDetector final : public KeypointDetector {
 public:
  DopeDetector(const DopeDetectorOptions& options, const std::filesystem::path& base,
               const std::vector<ObjectModel>& models)
      : options_(options), device_(options.device) {
    if (device_.is_cuda() && !torch::cuda::is_available()) {
      throw std::runtime_error("objects.dope.device: CUDA is not available in this libtorch build");
    }
    for (const auto& [name, path] : options.weights) {
      if (FindObjectModel(models, name) == nullptr) {
        throw std::runtime_error("objects.dope.weights: '" + name + "' is not a known object of the capture");
      }
      DopeNetwork network;
      const std::filesystem::path file = base / path;  // an absolute path stays itself
      LoadDopeWeights(file, network);
      network->to(device_);
      network->eval();
      networks_.emplace_back(name, network);
    }
  }

  std::vector<CuboidDetection> Detect(std::size_t /*frame*/, const cv::Mat& image, const Camera& /*camera*/,
                                      const SiftFeatures* /*sift*/) const override {
    THROW_CHECK(image.type() == CV_8UC3);
    const double scale = image.rows > options_.max_height ? static_cast<double>(options_.max_height) / image.rows : 1.0;
    cv::Mat scaled = image;
    if (scale < 1) {
      cv::resize(image, scaled, cv::Size(static_cast<int>(std::lround(image.cols * scale)), options_.max_height), 0, 0,
                 cv::INTER_AREA);
    }
    cv::Mat rgb;
    cv::cvtColor(scaled, rgb, cv::COLOR_BGR2RGB);
    rgb.convertTo(rgb, CV_32FC3, 1.0 / 255);
    const bool imagenet = options_.normalization == "imagenet";
    const cv::Scalar mean = imagenet ? cv::Scalar(0.485, 0.456, 0.406) : cv::Scalar(0.5, 0.5, 0.5);
    const cv::Scalar stddev = imagenet ? cv::Scalar(0.229, 0.224, 0.225) : cv::Scalar(0.5, 0.5, 0.5);
    cv::subtract(rgb, mean, rgb);
    cv::divide(rgb, stddev, rgb);
    torch::NoGradGuard no_grad;
    const torch::Tensor input =
        torch::from_blob(rgb.data, {1, rgb.rows, rgb.cols, 3}, torch::kFloat32).permute({0, 3, 1, 2}).contiguous().to(device_);
    std::vector<CuboidDetection> detections;
    for (auto& [name, network] : networks_) {
      const auto [belief, affinity] = network->forward(input);
      const std::vector<cv::Mat> belief_maps = ToMats(belief), affinity_maps = ToMats(affinity);
      for (CuboidDetection& d : DecodeDope(belief_maps, affinity_maps, options_.decoding)) {
        d.object = name;
        // Back to the full image: pixel centres map as (p + 0.5) / scale - 0.5.
        for (Eigen::Vector2d& p : d.keypoints_px) p = (p.array() + 0.5) / scale - 0.5;
        detections.push_back(d);
      }
    }
    return detections;
  }

  std::string Name() const override { return "dope"; }

 private:
  static std::vector<cv::Mat> ToMats(const torch::Tensor& maps) {
    const torch::Tensor cpu = maps.to(torch::kCPU).contiguous();
    std::vector<cv::Mat> mats;
    for (int64_t c = 0; c < cpu.size(1); ++c) {
      mats.push_back(cv::Mat(static_cast<int>(cpu.size(2)), static_cast<int>(cpu.size(3)), CV_32F,
                             cpu[0][c].data_ptr<float>())
                         .clone());
    }
    return mats;
  }

  DopeDetectorOptions options_;
  torch::Device device_;
  // libtorch's forward() is not const, but inference without gradients only reads the modules,
  // so frames may run in parallel.
  mutable std::vector<std::pair<std::string, DopeNetwork>> networks_;
};

}  // namespace

}  // namespace mvf

void MvfMakeDopeDetector(const std::vector<mvf::ObjectModel>& models, const mvf::DopeDetectorOptions& options,
                         const std::filesystem::path& base, std::unique_ptr<mvf::KeypointDetector>* detector) {
  THROW_CHECK_OPTIONS(options);
  *detector = std::make_unique<mvf::DopeDetector>(options, base, models);
}
