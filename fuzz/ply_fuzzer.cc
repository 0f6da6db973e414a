// libFuzzer target: PLY, read as a point cloud and as a mesh.
#include "fuzz/fuzz_input.h"
#include "mvf/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = mvf::fuzz::WriteInput("input.ply", data, size);
  mvf::fuzz::Expect([&] { mvf::ReadPointCloudPly(file); });
  mvf::fuzz::Expect([&] { mvf::ReadMesh(file); });
  return 0;
}
