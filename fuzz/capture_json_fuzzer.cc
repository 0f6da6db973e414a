// libFuzzer target: scene.json (ReadCapture without decoding images).
#include "fuzz/fuzz_input.h"
#include "mvf/io/capture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = mvf::fuzz::WriteInput("scene.json", data, size);
  mvf::fuzz::Expect([&] { mvf::ReadCapture(file.parent_path(), {.check_images = false}); });
  return 0;
}
