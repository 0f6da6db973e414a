// The shared part of the bag fuzz targets: every message of a bag through the decoder of its type.
#pragma once

#include "fuzz/fuzz_input.h"
#include "mvf/ros/bag.h"

namespace mvf::fuzz {

inline void DecodeEveryMessage(const Bag& bag) {
  bag.ForEachMessage([](const BagMessage& message) {
    const std::optional<RosMessageType> type = RosMessageTypeOf(message.type);
    if (!type) return;
    Expect([&] {
      switch (*type) {
        case RosMessageType::kImage: DecodeRosImage(message.data, message.wire, "image"); break;
        case RosMessageType::kCompressedImage: DecodeRosCompressedImage(message.data, message.wire, "image"); break;
        case RosMessageType::kCameraInfo: DecodeRosCameraInfo(message.data, message.wire, "info"); break;
        case RosMessageType::kTfMessage: DecodeRosTfMessage(message.data, message.wire, "tf"); break;
        case RosMessageType::kImu: DecodeRosImu(message.data, message.wire, "imu"); break;
      }
    });
  });
}

}  // namespace mvf::fuzz
