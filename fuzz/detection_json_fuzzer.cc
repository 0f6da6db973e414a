// libFuzzer target: a detection file (mvfusion-detections/1).
#include "fuzz/fuzz_input.h"
#include "mvf/io/detection_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = mvf::fuzz::WriteInput("000000.json", data, size);
  mvf::fuzz::Expect([&] { mvf::ReadDetectionFile(file, {"Ketchup", "Mustard"}); });
  return 0;
}
