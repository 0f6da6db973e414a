#include "mvf/scene/stage_cache.h"

#include <algorithm>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "mvf/io/atomic_file.h"
#include "mvf/io/file_stamp.h"
#include "mvf/io/json_fields.h"

namespace mvf {

namespace {

constexpr const char* kStagesFormat = "mvfusion-stages/1";

}  // namespace

std::string CaptureFingerprint(const Capture& capture) {
  std::vector<std::string> parts = {ReadFileToString(capture.folder / "scene.json")};
  for (std::size_t i = 0; i < capture.frames.size(); ++i) parts.push_back(FileStamp(capture.ImagePath(i)));
  for (std::size_t j = 0; j < capture.objects.size(); ++j) parts.push_back(FileStamp(capture.MeshPath(j)));
  return HashKey(parts);
}

StageCache::StageCache(std::filesystem::path out) : out_(std::move(out)) {
  const std::filesystem::path file = out_ / "stages.json";
  if (!std::filesystem::exists(file)) return;
  try {
    const nlohmann::json json = ReadJsonFile(file);
    if (json.value("format", "") != kStagesFormat) throw std::runtime_error("not " + std::string(kStagesFormat));
    for (const auto& [stage, key] : json.at("stages").items()) keys_.emplace_back(stage, key.get<std::string>());
  } catch (const std::exception& error) {
    spdlog::warn("run: {}: ignored ({}); every level is recomputed", file.string(), error.what());
    keys_.clear();
  }
}

bool StageCache::Holds(const std::string& stage, const std::string& key) const {
  return std::find(keys_.begin(), keys_.end(), std::pair(stage, key)) != keys_.end() &&
         std::filesystem::exists(File(stage));
}

std::filesystem::path StageCache::File(const std::string& stage) const { return out_ / "cache" / (stage + ".json"); }

void StageCache::Record(const std::string& stage, const std::string& key) {
  Forget(stage);
  keys_.emplace_back(stage, key);
  Write();
}

void StageCache::Forget(const std::string& stage) {
  const auto removed = std::remove_if(keys_.begin(), keys_.end(), [&](const auto& entry) { return entry.first == stage; });
  if (removed == keys_.end()) return;
  keys_.erase(removed, keys_.end());
  Write();
}

void StageCache::Write() const {
  nlohmann::json json = {{"format", kStagesFormat}, {"stages", nlohmann::json::object()}};
  for (const auto& [stage, key] : keys_) json["stages"][stage] = key;
  std::filesystem::create_directories(out_);
  WriteJsonAtomically(out_ / "stages.json", json);
}

}  // namespace mvf
