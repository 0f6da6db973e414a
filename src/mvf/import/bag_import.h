// A capture from a ROS bag (import/bag.h): the images of one topic, the camera of its
// CameraInfo, and each image's world_from_camera composed along TF at its header stamp.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "mvf/ros/bag.h"
#include "mvf/ros/tf_buffer.h"

namespace mvf {

struct BagImportOptions {
  // sensor_msgs/Image or CompressedImage topic; empty: the bag's only colour image topic (raw
  // topics in other encodings than the ones read, such as depth, are passed over).
  std::string image_topic;
  // sensor_msgs/CameraInfo topic; empty: the image topic's sibling `camera_info` (as
  // image_transport names it: /cam/image_raw and /cam/image_raw/compressed -> /cam/camera_info),
  // else the bag's only CameraInfo topic.
  std::string camera_info_topic;
  // The capture's world frame; empty: the root of the camera frame's TF tree.
  std::string world_frame;
  // The camera's optical frame (x right, y down, z forward); empty: the images' header.frame_id.
  std::string camera_frame;
  // Keyframes: every `every`-th image; of those, when a minimum below is > 0, only one that moved
  // at least `min_baseline_m` or turned at least `min_rotation_deg` from the last one kept.
  int every = 1;                 // >= 1
  double min_baseline_m = 0;     // >= 0
  double min_rotation_deg = 0;   // >= 0
  // Added to each image's header stamp before TF is looked up (the camera's clock offset).
  double time_offset_s = 0;
  // Images whose stamp lies outside a moving TF edge's samples (the camera ran before TF was
  // recorded or after it stopped) are left out and counted while they are at most this share of
  // the images; more is an error (a clock offset or the wrong frames). [0, 1]
  double max_outside_tf_fraction = 0.1;
  // sensor_msgs/Imu topic whose accelerometer gives scene.json's "gravity" (stamps on TF's clock,
  // its frame in TF); empty: the bag's only Imu topic, if it has one; "none": no gravity.
  std::string imu_topic;

  bool Check(std::string* why) const;
};

struct BagImportSummary {
  std::string image_topic, image_type, camera_info_topic, world_frame, camera_frame;
  std::size_t images_on_topic = 0;
  std::size_t frames = 0;  // the keyframes written
  std::size_t outside_tf = 0;  // images left out: their stamps lie outside TF's samples
  std::size_t tf_edges = 0, moving_tf_edges = 0;
  // The longest interval between the two TF samples any image pose was interpolated between.
  double largest_tf_gap_s = 0;
  double first_stamp_s = 0, last_stamp_s = 0;  // of the frames written
  // Gravity from the IMU (ImportBag's note): the topic, the readings it averaged, the direction in
  // the world frame (unit; nullopt where none was stated) and why none was, where it was not.
  std::string imu_topic;
  std::size_t imu_samples = 0;
  std::optional<Eigen::Vector3d> gravity;
  std::string no_gravity;
};

// What a bag holds, as `ros2 bag info` and `tf2_monitor` would show it (one pass).
struct BagDescription {
  struct Topic {
    std::string name, type;
    std::size_t messages = 0;
  };
  std::vector<Topic> topics;  // by name
  std::vector<TfBuffer::EdgeInfo> tf_edges;
  double first_log_s = 0, last_log_s = 0;
  std::size_t messages = 0;
};
BagDescription DescribeBag(const Bag& bag);

// Reads `bag` twice (headers and TF, then the chosen images) and writes the capture folder `out`
// (import/capture_folder.h): images/NNNNNN.png for raw images (identical pixels), the jpeg or png
// bytes as they are for compressed ones, scene.json with the camera and every frame's pose and
// stamp. Throws std::runtime_error naming the bag, the topic or frame and the problem: a missing
// topic, an unknown encoding, a CameraInfo that changes or has a model other than plumb_bob,
// binning or a region of interest, TF that does not connect the frames, more images outside the
// TF samples than `max_outside_tf_fraction` (fewer are left out, with a warning).
// Gravity: each IMU reading within TF's samples is turned into the world frame at its stamp, and
// their mean, negated, is scene.json's "gravity" where it looks like gravity: a magnitude of
// 8-11.5 m/s^2 and the readings agreeing (the mean's length at least 0.98 of the lengths' mean, so
// an arm that accelerated hard or a frame TF has wrong states none, with a warning).
BagImportSummary ImportBag(const Bag& bag, const BagImportOptions& options, const std::filesystem::path& out);

}  // namespace mvf
