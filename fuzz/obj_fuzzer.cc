// libFuzzer target: OBJ meshes (tinyobjloader and our checks; the .mtl it may name is absent).
#include "fuzz/fuzz_input.h"
#include "mvf/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = mvf::fuzz::WriteInput("input.obj", data, size);
  mvf::fuzz::Expect([&] { mvf::ReadMesh(file); });
  return 0;
}
