// Error paths and wire details of the message decoder; the decoding of real messages is tested
// against independent writers in bag_import_test.cc.
#include "mvf/ros/ros_messages.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

// Appends little-endian values.
struct Bytes {
  std::vector<std::uint8_t> data;
  template <class T>
  Bytes& Add(T value) {
    const auto* raw = reinterpret_cast<const std::uint8_t*>(&value);
    data.insert(data.end(), raw, raw + sizeof(T));
    return *this;
  }
  Bytes& Text(const std::string& text, bool nul) {
    Add<std::uint32_t>(static_cast<std::uint32_t>(text.size() + (nul ? 1 : 0)));
    data.insert(data.end(), text.begin(), text.end());
    if (nul) data.push_back(0);
    return *this;
  }
};

std::string ErrorOf(const std::vector<std::uint8_t>& bytes, RosWire wire) {
  try {
    DecodeRosCompressedImage(bytes, wire, "bag: /image");
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(RosMessages, CdrAlignsAfterTheEncapsulationAndRos1Packs) {
  // CompressedImage: header (stamp, frame_id "cam"), format "png", data {1, 2, 3}.
  Bytes cdr;
  cdr.Add<std::uint8_t>(0).Add<std::uint8_t>(1).Add<std::uint16_t>(0);  // CDR_LE
  cdr.Add<std::int32_t>(12).Add<std::uint32_t>(500).Text("cam", true);  // 4 + 4 + 4 + 4 bytes: aligned
  cdr.Text("png", true);
  cdr.Add<std::uint32_t>(3).Add<std::uint8_t>(1).Add<std::uint8_t>(2).Add<std::uint8_t>(3);
  const RosCompressedImage a = DecodeRosCompressedImage(cdr.data, RosWire::kCdr, "bag");
  EXPECT_EQ(a.header.stamp_ns, 12000000500);
  EXPECT_EQ(a.header.frame_id, "cam");
  EXPECT_EQ(a.format, "png");
  EXPECT_EQ(std::vector<std::uint8_t>(a.data.begin(), a.data.end()), (std::vector<std::uint8_t>{1, 2, 3}));

  Bytes ros1;
  ros1.Add<std::uint32_t>(7).Add<std::uint32_t>(12).Add<std::uint32_t>(500).Text("cam", false).Text("jpeg", false);
  ros1.Add<std::uint32_t>(1).Add<std::uint8_t>(9);
  const RosCompressedImage b = DecodeRosCompressedImage(ros1.data, RosWire::kRos1, "bag");
  EXPECT_EQ(b.header.stamp_ns, 12000000500);
  EXPECT_EQ(b.format, "jpeg");
  ASSERT_EQ(b.data.size(), 1u);
  EXPECT_EQ(b.data[0], 9);
}

TEST(RosMessages, CameraInfoAlignsItsDoublesToEight) {
  Bytes cdr;
  cdr.Add<std::uint8_t>(0).Add<std::uint8_t>(1).Add<std::uint16_t>(0);
  cdr.Add<std::int32_t>(1).Add<std::uint32_t>(0).Text("c", true);  // 4 + 4 + 4 + 2 = 14
  cdr.Add<std::uint16_t>(0);                                        // pad to 16 for the uint32s
  cdr.Add<std::uint32_t>(480).Add<std::uint32_t>(640).Text("plumb_bob", true);  // 16 + 8 + 14 = 38
  cdr.Add<std::uint16_t>(0).Add<std::uint32_t>(5);  // pad to 40, the count of d (ends at 44)
  cdr.Add<std::uint32_t>(0);                        // pad to 48 for the doubles
  for (int i = 0; i < 5; ++i) cdr.Add<double>(0.1 * (i + 1));
  for (int i = 0; i < 9 + 9 + 12; ++i) cdr.Add<double>(i);
  for (int i = 0; i < 6; ++i) cdr.Add<std::uint32_t>(0);
  cdr.Add<std::uint8_t>(0);
  const RosCameraInfo info = DecodeRosCameraInfo(cdr.data, RosWire::kCdr, "bag");
  EXPECT_EQ(info.width, 640u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  ASSERT_EQ(info.d.size(), 5u);
  EXPECT_DOUBLE_EQ(info.d[4], 0.5);
  EXPECT_DOUBLE_EQ(info.k[2], 2.0);
}

TEST(RosMessages, BadBytesNameTheFieldAndTheProblem) {
  Bytes big_endian;
  big_endian.Add<std::uint8_t>(0).Add<std::uint8_t>(0).Add<std::uint16_t>(0);
  EXPECT_NE(ErrorOf(big_endian.data, RosWire::kCdr).find("bag: /image: CDR encapsulation 0,0 is not plain little-endian CDR"),
            std::string::npos);
  Bytes truncated;
  truncated.Add<std::uint8_t>(0).Add<std::uint8_t>(1).Add<std::uint16_t>(0).Add<std::int32_t>(1);
  EXPECT_NE(ErrorOf(truncated.data, RosWire::kCdr).find("header.stamp: the message ends at byte 8"), std::string::npos);
  Bytes long_string;
  long_string.Add<std::uint32_t>(0).Add<std::uint32_t>(1).Add<std::uint32_t>(0).Add<std::uint32_t>(1000);
  EXPECT_NE(ErrorOf(long_string.data, RosWire::kRos1).find("header.frame_id: the message ends at byte 16, 1000 bytes needed"),
            std::string::npos);
  Bytes nanoseconds;
  nanoseconds.Add<std::uint32_t>(0).Add<std::uint32_t>(1).Add<std::uint32_t>(1000000000);
  EXPECT_NE(ErrorOf(nanoseconds.data, RosWire::kRos1).find("1000000000 nanoseconds"), std::string::npos);
}

}  // namespace
}  // namespace mvf
