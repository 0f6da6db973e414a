#include "mvf/io/detection_io.h"

#include <algorithm>

#include "mvf/io/atomic_file.h"
#include "mvf/io/json_fields.h"

namespace mvf {

std::filesystem::path DetectionFilePath(const std::filesystem::path& folder, const std::string& image) {
  return folder / (std::filesystem::path(image).stem().string() + ".json");
}

std::vector<CuboidDetection> ReadDetectionFile(const std::filesystem::path& file,
                                               const std::vector<std::string>& object_names) {
  const nlohmann::json root = ReadJsonFile(file);
  const JsonFields fields(file);
  const std::string format = fields.String(fields.Member(root, "", "format"), "format");
  if (format != kDetectionsFormat) {
    fields.Fail("format", "expected \"" + std::string(kDetectionsFormat) + "\", got \"" + format + "\"");
  }
  std::vector<CuboidDetection> detections;
  const nlohmann::json& list = fields.Array(fields.Member(root, "", "detections"), "detections");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = Field("detections", i);
    CuboidDetection detection;
    detection.object = fields.String(fields.Member(list[i], at, "name"), Field(at, "name"));
    if (std::find(object_names.begin(), object_names.end(), detection.object) == object_names.end()) {
      fields.Fail(Field(at, "name"), "'" + detection.object + "' is not a known object of scene.json");
    }
    const std::string keypoints_at = Field(at, "keypoints");
    const nlohmann::json& keypoints = fields.Array(fields.Member(list[i], at, "keypoints"), keypoints_at, kNumCuboidKeypoints);
    const nlohmann::json* confidence = fields.OptionalMember(list[i], at, "confidence");
    if (confidence != nullptr) fields.Array(*confidence, Field(at, "confidence"), kNumCuboidKeypoints);
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      if (keypoints[k].is_null()) continue;
      const std::string point_at = Field(keypoints_at, k);
      const nlohmann::json& point = fields.Array(keypoints[k], point_at, 2);
      detection.keypoints_px[k] = Eigen::Vector2d(fields.Number(point[0], Field(point_at, 0)),
                                                  fields.Number(point[1], Field(point_at, 1)));
      double c = 1;
      if (confidence != nullptr) {
        const std::string c_at = Field(Field(at, "confidence"), k);
        c = fields.Number((*confidence)[k], c_at);
        if (!(c > 0 && c <= 1)) fields.Fail(c_at, "a present keypoint's confidence must be in (0, 1]");
      }
      detection.confidence[k] = c;
    }
    detections.push_back(detection);
  }
  return detections;
}

void WriteDetectionFile(const std::filesystem::path& file, const std::string& image,
                        const std::vector<CuboidDetection>& detections) {
  nlohmann::json list = nlohmann::json::array();
  for (const CuboidDetection& d : detections) {
    nlohmann::json keypoints = nlohmann::json::array(), confidence = nlohmann::json::array();
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      keypoints.push_back(d.Has(k) ? nlohmann::json{d.keypoints_px[k].x(), d.keypoints_px[k].y()} : nlohmann::json());
      confidence.push_back(d.confidence[k]);
    }
    list.push_back({{"name", d.object}, {"keypoints", keypoints}, {"confidence", confidence}});
  }
  WriteJsonAtomically(file, {{"format", kDetectionsFormat}, {"image", image}, {"detections", list}});
}

}  // namespace mvf
