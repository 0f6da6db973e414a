#include "mvf/import/bag_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "mvf/import/capture_folder.h"
#include "mvf/ros/tf_buffer.h"
#include "mvf/io/atomic_file.h"
#include "mvf/io/image_io.h"

namespace mvf {
namespace {

struct TopicInfo {
  std::string type;
  std::size_t count = 0;
};

struct ImageStamp {
  RosTimeNs stamp_ns = 0;
  std::string frame_id;
  std::size_t ordinal = 0;  // the message's index on its topic, in storage order
};

struct ImuReading {
  RosTimeNs stamp_ns = 0;
  std::string frame_id;
  Eigen::Vector3d specific_force;  // m/s^2 in frame_id
};

struct CameraInfoRecord {
  RosCameraInfo first;
  std::string change;  // the first message that differs from the first one, when one does
};

// What the first pass over a bag learns: every topic, TF, the image stamps, the CameraInfos.
struct BagContents {
  std::map<std::string, TopicInfo> topics;
  RosTimeNs first_log_ns = std::numeric_limits<RosTimeNs>::max(), last_log_ns = std::numeric_limits<RosTimeNs>::min();
  std::size_t messages = 0;
  TfBuffer tf;
  std::map<std::string, std::vector<ImageStamp>> images;  // by topic
  std::map<std::string, std::string> encodings;           // of each raw image topic's first image
  std::map<std::string, CameraInfoRecord> camera_infos;   // by topic
  std::map<std::string, std::vector<ImuReading>> imus;    // by topic
};

std::string Seconds(RosTimeNs stamp_ns) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6f", static_cast<double>(stamp_ns) * 1e-9);
  return text;
}

std::string MessageContext(const BagMessage& message) {
  return std::string(message.where) + ": " + std::string(message.topic) + " (" + std::string(message.type) + ")";
}

bool IsTfTopic(std::string_view topic, bool* is_static) {
  *is_static = topic == "/tf_static" || topic == "tf_static";
  return *is_static || topic == "/tf" || topic == "tf";
}

std::string CameraInfoDifference(const RosCameraInfo& a, const RosCameraInfo& b) {
  if (a.width != b.width || a.height != b.height) return "the image size";
  if (a.distortion_model != b.distortion_model) return "distortion_model";
  if (a.k != b.k) return "k";
  if (a.d != b.d) return "d";
  return "";
}

BagContents ReadContents(const Bag& bag) {
  BagContents contents;
  bag.ForEachMessage([&](const BagMessage& message) {
    ++contents.messages;
    contents.first_log_ns = std::min(contents.first_log_ns, message.log_time_ns);
    contents.last_log_ns = std::max(contents.last_log_ns, message.log_time_ns);
    TopicInfo& topic = contents.topics[std::string(message.topic)];
    topic.type = message.type;
    const std::size_t ordinal = topic.count++;
    const std::optional<RosMessageType> type = RosMessageTypeOf(message.type);
    if (!type) return;
    bool is_static = false;
    if (*type == RosMessageType::kTfMessage) {
      if (!IsTfTopic(message.topic, &is_static)) return;
      const std::string context = MessageContext(message);
      for (const RosTransform& transform : DecodeRosTfMessage(message.data, message.wire, context)) {
        try {
          contents.tf.Add(transform, is_static);
        } catch (const std::runtime_error& error) {
          throw std::runtime_error(context + ": " + error.what());
        }
      }
    } else if (*type == RosMessageType::kCameraInfo) {
      const RosCameraInfo info = DecodeRosCameraInfo(message.data, message.wire, MessageContext(message));
      auto [record, inserted] = contents.camera_infos.try_emplace(std::string(message.topic));
      if (inserted) {
        record->second.first = info;
      } else if (record->second.change.empty()) {
        const std::string field = CameraInfoDifference(record->second.first, info);
        if (!field.empty()) record->second.change = "message " + std::to_string(ordinal) + " changes " + field;
      }
    } else if (*type == RosMessageType::kImu) {
      const RosImu imu = DecodeRosImu(message.data, message.wire, MessageContext(message));
      contents.imus[std::string(message.topic)].push_back({imu.header.stamp_ns, imu.header.frame_id, imu.linear_acceleration});
    } else if (*type == RosMessageType::kImage) {
      const RosImage image = DecodeRosImage(message.data, message.wire, MessageContext(message));
      contents.images[std::string(message.topic)].push_back({image.header.stamp_ns, image.header.frame_id, ordinal});
      contents.encodings.try_emplace(std::string(message.topic), image.encoding);
    } else {
      const RosHeader header = DecodeRosHeader(message.data, message.wire, MessageContext(message));
      contents.images[std::string(message.topic)].push_back({header.stamp_ns, header.frame_id, ordinal});
    }
  });
  return contents;
}

std::string ListTopics(const BagContents& contents, const std::set<RosMessageType>& types) {
  std::string list;
  for (const auto& [name, topic] : contents.topics) {
    const std::optional<RosMessageType> type = RosMessageTypeOf(topic.type);
    if (!types.empty() && (!type || types.count(*type) == 0)) continue;
    list += (list.empty() ? "" : ", ") + name + " (" + topic.type + ", " + std::to_string(topic.count) + ")";
  }
  return list.empty() ? "none" : list;
}

// The raw encodings a camera driver publishes that the import reads: channels and the OpenCV
// conversion to BGR (-1: none).
struct RawEncoding {
  const char* name;
  int channels;
  int conversion;
};
constexpr RawEncoding kRawEncodings[] = {
    {"rgb8", 3, cv::COLOR_RGB2BGR}, {"bgr8", 3, -1}, {"rgba8", 4, cv::COLOR_RGBA2BGR}, {"bgra8", 4, cv::COLOR_BGRA2BGR}, {"mono8", 1, -1}};

const RawEncoding* FindRawEncoding(const std::string& encoding) {
  for (const RawEncoding& known : kRawEncodings) {
    if (encoding == known.name) return &known;
  }
  return nullptr;
}

std::string ChooseImageTopic(const Bag& bag, const BagContents& contents, const std::string& requested) {
  const std::set<RosMessageType> image_types{RosMessageType::kImage, RosMessageType::kCompressedImage};
  if (!requested.empty()) {
    if (contents.images.count(requested) == 0) {
      throw std::runtime_error(bag.path().string() + ": no images on topic '" + requested +
                               "' (image topics: " + ListTopics(contents, image_types) + ")");
    }
    return requested;
  }
  // The colour topics: compressed ones, raw ones in an encoding the import reads (not a depth
  // camera's 16UC1 or 32FC1).
  std::vector<std::string> colour;
  for (const auto& [topic, stamps] : contents.images) {
    const auto encoding = contents.encodings.find(topic);
    if (encoding == contents.encodings.end() || FindRawEncoding(encoding->second) != nullptr) colour.push_back(topic);
  }
  // A bag with one image topic takes it whatever its encoding (the import then names the encoding).
  if (colour.empty() && contents.images.size() == 1) colour.push_back(contents.images.begin()->first);
  if (colour.size() != 1) {
    throw std::runtime_error(bag.path().string() + ": " +
                             (contents.images.empty() ? std::string("no sensor_msgs Image or CompressedImage topic")
                              : colour.empty()        ? "no image topic in a colour encoding: " + ListTopics(contents, image_types)
                                                      : "several image topics: " + ListTopics(contents, image_types) +
                                                            "; choose one with --image-topic"));
  }
  return colour.front();
}

std::string ChooseCameraInfoTopic(const Bag& bag, const BagContents& contents, const std::string& image_topic,
                                  const std::string& requested) {
  const std::string list = ListTopics(contents, {RosMessageType::kCameraInfo});
  if (!requested.empty()) {
    if (contents.camera_infos.count(requested) == 0) {
      throw std::runtime_error(bag.path().string() + ": no CameraInfo on topic '" + requested + "' (CameraInfo topics: " + list + ")");
    }
    return requested;
  }
  std::string base = image_topic;
  if (base.size() > 11 && base.ends_with("/compressed")) base.resize(base.size() - 11);
  const std::string sibling = base.substr(0, base.rfind('/') + 1) + "camera_info";
  if (contents.camera_infos.count(sibling) > 0) return sibling;
  if (contents.camera_infos.size() == 1) return contents.camera_infos.begin()->first;
  throw std::runtime_error(bag.path().string() + ": no CameraInfo on " + sibling + " (CameraInfo topics: " + list +
                           "); choose one with --camera-info-topic");
}

Camera CameraFromInfo(const Bag& bag, const std::string& topic, const CameraInfoRecord& record) {
  const RosCameraInfo& info = record.first;
  const std::string where = bag.path().string() + ": " + topic + ": ";
  if (!record.change.empty()) throw std::runtime_error(where + "the camera is not constant over the bag: " + record.change);
  if (info.distortion_model != "plumb_bob" && !(info.distortion_model.empty() && info.d.empty())) {
    throw std::runtime_error(where + "distortion_model '" + info.distortion_model +
                             "' is not read (plumb_bob only; rectify the images or record plumb_bob)");
  }
  if (info.d.size() > 5 || (info.distortion_model == "plumb_bob" && !info.d.empty() && info.d.size() != 5)) {
    throw std::runtime_error(where + "plumb_bob with " + std::to_string(info.d.size()) + " coefficients (5 expected)");
  }
  if (info.binning_x > 1 || info.binning_y > 1) {
    throw std::runtime_error(where + "binning " + std::to_string(info.binning_x) + "x" + std::to_string(info.binning_y) +
                             " is not read (images at full resolution only)");
  }
  const bool full_roi = (info.roi_width == 0 || info.roi_width == info.width) && (info.roi_height == 0 || info.roi_height == info.height) &&
                        info.roi_x_offset == 0 && info.roi_y_offset == 0;
  if (!full_roi) throw std::runtime_error(where + "a region of interest is not read (images of the full sensor only)");
  Camera camera;
  camera.width = static_cast<int>(info.width);
  camera.height = static_cast<int>(info.height);
  camera.fx = info.k[0];
  camera.cx = info.k[2];
  camera.fy = info.k[4];
  camera.cy = info.k[5];
  for (std::size_t i = 0; i < info.d.size(); ++i) camera.distortion[i] = info.d[i];
  std::string why;
  if (!camera.Check(&why)) throw std::runtime_error(where + "not a camera: " + why);
  return camera;
}

// The pixels of a raw image as BGR (or grey).
cv::Mat RawImageToBgr(const RosImage& image, const std::string& context) {
  const RawEncoding* encoding = FindRawEncoding(image.encoding);
  if (encoding == nullptr) {
    throw std::runtime_error(context + ": encoding '" + image.encoding + "' is not read (rgb8, bgr8, rgba8, bgra8, mono8)");
  }
  const int channels = encoding->channels, conversion = encoding->conversion;
  const std::size_t row = static_cast<std::size_t>(image.width) * channels;
  if (image.step < row || image.data.size() < static_cast<std::size_t>(image.step) * image.height) {
    throw std::runtime_error(context + ": " + std::to_string(image.data.size()) + " bytes for " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " " + image.encoding + " with step " + std::to_string(image.step));
  }
  const cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC(channels),
                     const_cast<std::uint8_t*>(image.data.data()), image.step);
  cv::Mat out;
  if (conversion >= 0) cv::cvtColor(view, out, conversion);
  else out = view.clone();
  return out;
}

std::string CompressedExtension(const RosCompressedImage& image, const std::string& context) {
  const std::span<const std::uint8_t> d = image.data;
  if (d.size() >= 3 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF) return ".jpg";
  if (d.size() >= 8 && d[0] == 0x89 && d[1] == 'P' && d[2] == 'N' && d[3] == 'G') return ".png";
  throw std::runtime_error(context + ": format '" + image.format + "' holds neither JPEG nor PNG bytes");
}

// The keyframes among `poses` (indices into it).
std::vector<std::size_t> ChooseKeyframes(const std::vector<Rigid3d>& poses, const BagImportOptions& options) {
  std::vector<std::size_t> keep;
  const bool by_motion = options.min_baseline_m > 0 || options.min_rotation_deg > 0;
  for (std::size_t i = 0; i < poses.size(); i += static_cast<std::size_t>(options.every)) {
    if (by_motion && !keep.empty()) {
      const Rigid3d& last = poses[keep.back()];
      const bool moved = options.min_baseline_m > 0 && (poses[i].translation - last.translation).norm() >= options.min_baseline_m;
      const bool turned = options.min_rotation_deg > 0 && RotationDistanceDeg(poses[i], last) >= options.min_rotation_deg;
      if (!moved && !turned) continue;
    }
    keep.push_back(i);
  }
  return keep;
}

// scene.json's gravity from the chosen IMU topic (ImportBag's note); the summary's imu fields.
void GravityFromImu(const Bag& bag, const BagContents& contents, const BagImportOptions& options,
                    BagImportSummary* summary) {
  if (options.imu_topic == "none") return;
  if (!options.imu_topic.empty()) {
    if (contents.imus.count(options.imu_topic) == 0) {
      throw std::runtime_error(bag.path().string() + ": no sensor_msgs/Imu on topic '" + options.imu_topic +
                               "' (Imu topics: " + ListTopics(contents, {RosMessageType::kImu}) + ")");
    }
    summary->imu_topic = options.imu_topic;
  } else if (contents.imus.size() == 1) {
    summary->imu_topic = contents.imus.begin()->first;
  } else {
    if (contents.imus.size() > 1) {
      summary->no_gravity = "several Imu topics (" + ListTopics(contents, {RosMessageType::kImu}) + "); choose one with --imu-topic";
    }
    return;
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double lengths = 0;
  std::string problem;
  for (const ImuReading& reading : contents.imus.at(summary->imu_topic)) {
    if (!reading.specific_force.allFinite()) continue;  // a driver's NaN for "no reading"
    try {
      const TfLookup lookup = contents.tf.Lookup(summary->world_frame, reading.frame_id, reading.stamp_ns);
      const Eigen::Vector3d force = lookup.target_from_source.rotation * reading.specific_force;
      sum += force;
      lengths += force.norm();
      ++summary->imu_samples;
    } catch (const TfExtrapolationError&) {
      // Before or after TF's samples: not placed.
    } catch (const std::runtime_error& error) {
      if (problem.empty()) problem = error.what();
    }
  }
  const double n = static_cast<double>(summary->imu_samples);
  const double magnitude = n > 0 ? sum.norm() / n : 0;
  char numbers[96];
  std::snprintf(numbers, sizeof(numbers), "a mean of %.2f m/s^2, %.3f of its readings' lengths", magnitude,
                lengths > 0 ? sum.norm() / lengths : 0.0);
  if (summary->imu_samples == 0) {
    summary->no_gravity = "no reading of " + summary->imu_topic + " in TF (" + (problem.empty() ? "all outside its samples" : problem) + ")";
  } else if (magnitude < 8 || magnitude > 11.5) {
    summary->no_gravity = summary->imu_topic + ": " + numbers + ", not gravity's 9.81 (units, or no accelerometer)";
  } else if (sum.norm() < 0.98 * lengths) {
    summary->no_gravity = summary->imu_topic + ": " + numbers + ": the readings disagree (the arm accelerating, or the IMU's frame wrong in TF)";
  } else {
    summary->gravity = -sum.normalized();  // an accelerometer at rest reads the push against gravity
  }
}

}  // namespace

BagDescription DescribeBag(const Bag& bag) {
  const BagContents contents = ReadContents(bag);
  BagDescription description;
  for (const auto& [name, topic] : contents.topics) description.topics.push_back({name, topic.type, topic.count});
  description.tf_edges = contents.tf.Edges();
  description.messages = contents.messages;
  if (contents.messages > 0) {
    description.first_log_s = static_cast<double>(contents.first_log_ns) * 1e-9;
    description.last_log_s = static_cast<double>(contents.last_log_ns) * 1e-9;
  }
  return description;
}

bool BagImportOptions::Check(std::string* why) const {
  if (every < 1) { *why = "every = " + std::to_string(every) + ": must be >= 1"; return false; }
  if (!(min_baseline_m >= 0)) { *why = "min_baseline_m = " + std::to_string(min_baseline_m) + ": must be >= 0"; return false; }
  if (!(min_rotation_deg >= 0)) { *why = "min_rotation_deg = " + std::to_string(min_rotation_deg) + ": must be >= 0"; return false; }
  if (!std::isfinite(time_offset_s)) { *why = "time_offset_s must be finite"; return false; }
  if (!(max_outside_tf_fraction >= 0 && max_outside_tf_fraction <= 1)) {
    *why = "max_outside_tf_fraction = " + std::to_string(max_outside_tf_fraction) + ": must be in [0, 1]";
    return false;
  }
  return true;
}

BagImportSummary ImportBag(const Bag& bag, const BagImportOptions& options, const std::filesystem::path& out) {
  std::string why;
  if (!options.Check(&why)) throw std::invalid_argument("bag import options: " + why);
  const BagContents contents = ReadContents(bag);
  BagImportSummary summary;
  summary.image_topic = ChooseImageTopic(bag, contents, options.image_topic);
  summary.image_type = contents.topics.at(summary.image_topic).type;
  const bool compressed = RosMessageTypeOf(summary.image_type) == RosMessageType::kCompressedImage;
  summary.camera_info_topic = ChooseCameraInfoTopic(bag, contents, summary.image_topic, options.camera_info_topic);
  const Camera camera = CameraFromInfo(bag, summary.camera_info_topic, contents.camera_infos.at(summary.camera_info_topic));

  std::vector<ImageStamp> images = contents.images.at(summary.image_topic);
  std::stable_sort(images.begin(), images.end(), [](const ImageStamp& a, const ImageStamp& b) { return a.stamp_ns < b.stamp_ns; });
  summary.images_on_topic = images.size();
  summary.camera_frame = options.camera_frame.empty() ? images.front().frame_id : options.camera_frame;
  if (options.camera_frame.empty()) {
    for (const ImageStamp& image : images) {
      if (image.frame_id != summary.camera_frame) {
        throw std::runtime_error(bag.path().string() + ": " + summary.image_topic + ": images in two frames, '" + summary.camera_frame +
                                 "' and '" + image.frame_id + "'; choose the optical frame with --camera-frame");
      }
    }
  }
  if (contents.tf.EdgeCount() == 0) throw std::runtime_error(bag.path().string() + ": no TF (tf2_msgs/TFMessage on /tf or /tf_static)");
  const auto tf_error = [&](const std::string& problem) {
    return std::runtime_error(bag.path().string() + ": TF: " + problem);
  };
  try {
    summary.world_frame = options.world_frame.empty() ? contents.tf.Root(summary.camera_frame) : options.world_frame;
  } catch (const std::runtime_error& error) {
    throw tf_error(error.what());
  }
  const RosTimeNs offset_ns = static_cast<RosTimeNs>(std::llround(options.time_offset_s * 1e9));
  const auto image_context = [&](const ImageStamp& image) {
    return "image " + std::to_string(image.ordinal) + " on " + summary.image_topic + " (stamp " + Seconds(image.stamp_ns) + " s" +
           (offset_ns != 0 ? ", TF time " + Seconds(image.stamp_ns + offset_ns) + " s" : "") + "): ";
  };
  std::vector<Rigid3d> poses;
  std::vector<ImageStamp> posed;
  std::string first_outside;
  for (const ImageStamp& image : images) {
    try {
      const TfLookup lookup = contents.tf.Lookup(summary.world_frame, summary.camera_frame, image.stamp_ns + offset_ns);
      poses.push_back(lookup.target_from_source);
      posed.push_back(image);
      summary.largest_tf_gap_s = std::max(summary.largest_tf_gap_s, lookup.largest_gap_s);
    } catch (const TfExtrapolationError& error) {
      if (first_outside.empty()) first_outside = image_context(image) + error.what();
      ++summary.outside_tf;
    } catch (const std::runtime_error& error) {
      throw tf_error(image_context(image) + error.what());
    }
  }
  if (summary.outside_tf > options.max_outside_tf_fraction * static_cast<double>(images.size()) || posed.empty()) {
    throw tf_error(std::to_string(summary.outside_tf) + " of " + std::to_string(images.size()) + " images outside TF's samples, the first: " +
                   first_outside);
  }
  if (summary.outside_tf > 0) {
    spdlog::warn("{}: {} of {} images left out: their stamps lie outside TF's samples (the first: {})", bag.path().string(),
                 summary.outside_tf, images.size(), first_outside);
  }
  images = std::move(posed);
  summary.tf_edges = contents.tf.EdgeCount();
  summary.moving_tf_edges = contents.tf.MovingEdgeCount();
  const std::vector<std::size_t> keyframes = ChooseKeyframes(poses, options);
  summary.frames = keyframes.size();
  summary.first_stamp_s = static_cast<double>(images[keyframes.front()].stamp_ns) * 1e-9;
  summary.last_stamp_s = static_cast<double>(images[keyframes.back()].stamp_ns) * 1e-9;

  GravityFromImu(bag, contents, options, &summary);
  if (!summary.no_gravity.empty()) spdlog::warn("{}: no gravity stated: {}", bag.path().string(), summary.no_gravity);

  std::map<std::size_t, std::size_t> frame_of_ordinal;
  for (std::size_t j = 0; j < keyframes.size(); ++j) frame_of_ordinal[images[keyframes[j]].ordinal] = j;
  WriteCaptureFolder(out, [&](const std::filesystem::path& staging) {
    Capture capture;
    capture.camera = camera;
    capture.gravity = summary.gravity;
    capture.frames.resize(keyframes.size());
    for (std::size_t j = 0; j < keyframes.size(); ++j) {
      const ImageStamp& image = images[keyframes[j]];
      capture.frames[j].world_from_camera = poses[keyframes[j]];
      capture.frames[j].camera = camera;
      capture.frames[j].stamp_s = static_cast<double>(image.stamp_ns) * 1e-9;
    }
    // Raw images are encoded as PNG in parallel, a batch at a time (the bag is read in order).
    std::vector<std::pair<std::filesystem::path, cv::Mat>> batch;
    const auto flush = [&] {
      tbb::parallel_for(std::size_t{0}, batch.size(), [&](std::size_t k) { WriteImage(batch[k].first, batch[k].second); });
      batch.clear();
    };
    std::size_t ordinal = 0;
    char name[32];
    bag.ForEachMessage([&](const BagMessage& message) {
      if (message.topic != summary.image_topic) return;
      const auto frame = frame_of_ordinal.find(ordinal++);
      if (frame == frame_of_ordinal.end()) return;
      const std::string context = MessageContext(message);
      std::string& path = capture.frames[frame->second].image;
      if (compressed) {
        const RosCompressedImage image = DecodeRosCompressedImage(message.data, message.wire, context);
        std::snprintf(name, sizeof(name), "images/%06zu", frame->second);
        path = name + CompressedExtension(image, context);
        WriteFileAtomically(staging / path, {reinterpret_cast<const char*>(image.data.data()), image.data.size()});
      } else {
        const RosImage image = DecodeRosImage(message.data, message.wire, context);
        if (image.width != static_cast<std::uint32_t>(camera.width) || image.height != static_cast<std::uint32_t>(camera.height)) {
          throw std::runtime_error(context + ": a " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                   " image, CameraInfo says " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
        }
        std::snprintf(name, sizeof(name), "images/%06zu.png", frame->second);
        path = name;
        batch.emplace_back(staging / path, RawImageToBgr(image, context));
        if (batch.size() >= 16) flush();
      }
    });
    flush();
    return capture;
  });
  return summary;
}

}  // namespace mvf
