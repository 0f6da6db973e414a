#include "mvf/scene/stage_cache.h"

#include <fstream>

#include <gtest/gtest.h>

#include "mvf/io/atomic_file.h"
#include "mvf/util/testing.h"

namespace mvf {
namespace {

void WriteText(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

TEST(StageCache, RecordsForgetsAndReadsBackWhatFinished) {
  const testing::ScopedTempDir dir;
  {
    StageCache cache(dir.path());
    EXPECT_FALSE(cache.Holds("level1", "k1"));  // no stages.json yet
    EXPECT_EQ(cache.File("level1"), dir.path() / "cache" / "level1.json");
    cache.Record("level1", "k1");
    EXPECT_FALSE(cache.Holds("level1", "k1"));  // recorded, but its file is not there
    WriteText(cache.File("level1"), "{}");
    EXPECT_TRUE(cache.Holds("level1", "k1"));
    EXPECT_FALSE(cache.Holds("level1", "k2"));  // another key
    cache.Record("level2", "k2");
    WriteText(cache.File("level2"), "{}");
    cache.Record("level1", "k3");  // a new key replaces the old one
    EXPECT_FALSE(cache.Holds("level1", "k1"));
  }
  StageCache reread(dir.path());  // from stages.json
  EXPECT_TRUE(reread.Holds("level1", "k3"));
  EXPECT_TRUE(reread.Holds("level2", "k2"));
  reread.Forget("level2");
  EXPECT_FALSE(StageCache(dir.path()).Holds("level2", "k2"));
  EXPECT_TRUE(StageCache(dir.path()).Holds("level1", "k3"));
}

TEST(StageCache, AnUnreadableOrForeignStagesFileCountsAsEmpty) {
  const testing::ScopedTempDir dir;
  WriteText(dir.path() / "cache" / "level1.json", "{}");
  for (const char* text : {"{not json", R"({"format": "other/1", "stages": {"level1": "k"}})",
                           R"({"format": "mvfusion-stages/1", "stages": {"level1": 3}})"}) {
    WriteText(dir.path() / "stages.json", text);
    EXPECT_FALSE(StageCache(dir.path()).Holds("level1", "k")) << text;
  }
  WriteText(dir.path() / "stages.json", R"({"format": "mvfusion-stages/1", "stages": {"level1": "k"}})");
  EXPECT_TRUE(StageCache(dir.path()).Holds("level1", "k"));
}

TEST(CaptureFingerprint, ChangesWithSceneJsonAndWithAnImageOrMeshFile) {
  const testing::ScopedTempDir dir;
  Capture capture;
  capture.folder = dir.path();
  capture.frames.resize(2);
  capture.frames[0].image = "images/0.png";
  capture.frames[1].image = "images/1.png";
  capture.objects.resize(1);
  capture.objects[0].mesh = "models/box.ply";
  WriteText(dir.path() / "scene.json", "{\"a\": 1}");
  WriteText(capture.ImagePath(0), "image 0");
  WriteText(capture.ImagePath(1), "image 1");
  WriteText(capture.MeshPath(0), "mesh");
  const std::string first = CaptureFingerprint(capture);
  EXPECT_EQ(CaptureFingerprint(capture), first);  // deterministic
  WriteText(capture.ImagePath(1), "image 1, edited");  // another size
  const std::string edited = CaptureFingerprint(capture);
  EXPECT_NE(edited, first);
  WriteText(capture.MeshPath(0), "MESH");  // the same size, a later time
  std::filesystem::last_write_time(capture.MeshPath(0),
                                   std::filesystem::last_write_time(capture.MeshPath(0)) + std::chrono::seconds(5));
  const std::string remeshed = CaptureFingerprint(capture);
  EXPECT_NE(remeshed, edited);
  WriteText(dir.path() / "scene.json", "{\"a\": 2}");
  EXPECT_NE(CaptureFingerprint(capture), remeshed);
}

}  // namespace
}  // namespace mvf
