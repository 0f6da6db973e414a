// Prints what a scene model holds: `read_scene OUT/scene_model.json`.
#include <cstdio>

#include "mvf/io/scene_model.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const mvf::SceneModel model = mvf::ReadSceneModel(argv[1]);
  std::printf("%zu frames, %zu levels, %zu primitives\n", model.frames.size(), model.levels.size(),
              model.primitives.size());
  return 0;
}
