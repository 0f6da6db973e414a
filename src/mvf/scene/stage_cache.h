// Resumable runs: `run` records in OUT/stages.json, for each level it finished, a key of
// everything that level's result depends on (the capture's files, the options it reads, the key
// of the level it builds on) and keeps the level's part of the scene model in OUT/cache/. A rerun
// whose key matches loads that part instead of computing it, so an interrupted run resumes after
// the last finished level and a run with changed options redoes only the levels they affect.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mvf/io/capture.h"
#include "mvf/io/file_stamp.h"

namespace mvf {

// What a capture's results depend on: scene.json's bytes, and the path, size and modification
// time of every image and mesh file it names (an edited image changes its size or time).
std::string CaptureFingerprint(const Capture& capture);

class StageCache {
 public:
  // Reads `out`/stages.json when it is there; an unreadable one counts as empty (nothing cached).
  explicit StageCache(std::filesystem::path out);
  // Whether `stage` finished with this key (and its cache file is there).
  bool Holds(const std::string& stage, const std::string& key) const;
  // `out`/cache/STAGE.json: where the stage keeps its part of the scene model.
  std::filesystem::path File(const std::string& stage) const;
  // Records that `stage` finished with `key` (its file written first); rewrites stages.json
  // atomically.
  void Record(const std::string& stage, const std::string& key);
  // Forgets `stage` (before it is recomputed, so that a run stopped halfway does not trust it).
  void Forget(const std::string& stage);

 private:
  void Write() const;
  std::filesystem::path out_;
  std::vector<std::pair<std::string, std::string>> keys_;  // stage, key
};

}  // namespace mvf
