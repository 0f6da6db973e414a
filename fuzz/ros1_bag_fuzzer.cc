// libFuzzer target: a ROS 1 bag, every record and every known message decoded.
#include "fuzz/bag_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = mvf::fuzz::WriteInput("input.bag", data, size);
  mvf::fuzz::Expect([&] { mvf::fuzz::DecodeEveryMessage(*mvf::OpenRos1Bag(file)); });
  return 0;
}
