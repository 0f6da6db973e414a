#include "mvf/ros/ros_message_writer.h"

#include <cstring>
#include <map>

namespace mvf {
namespace {

constexpr std::string_view kSeparator = "\n================================================================================\n";

std::string Definition(std::initializer_list<std::string_view> parts) {
  std::string text;
  for (std::string_view part : parts) {
    if (!text.empty()) text += kSeparator;
    text += part;
  }
  return text;
}

constexpr std::string_view kHeaderDefinition = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id";
constexpr std::string_view kTime = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
constexpr std::string_view kDuration = "MSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec";
constexpr std::string_view kVector3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z";
constexpr std::string_view kPoint = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z";
constexpr std::string_view kQuaternion = "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w";
constexpr std::string_view kPose = "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation";
constexpr std::string_view kColor = "MSG: std_msgs/ColorRGBA\nfloat32 r\nfloat32 g\nfloat32 b\nfloat32 a";

const std::map<std::string_view, std::string>& Definitions() {
  static const std::map<std::string_view, std::string> definitions = {
      {"tf2_msgs/msg/TFMessage",
       Definition({"geometry_msgs/TransformStamped[] transforms",
                   "MSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\nTransform transform",
                   "MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation", kVector3, kQuaternion, kHeaderDefinition, kTime})},
      {"sensor_msgs/msg/CompressedImage", Definition({"std_msgs/Header header\nstring format\nuint8[] data", kHeaderDefinition, kTime})},
      {"sensor_msgs/msg/Image",
       Definition({"std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\nuint32 step\nuint8[] data",
                   kHeaderDefinition, kTime})},
      {"sensor_msgs/msg/CameraInfo",
       Definition({"std_msgs/Header header\nuint32 height\nuint32 width\nstring distortion_model\nfloat64[] d\nfloat64[9] k\n"
                   "float64[9] r\nfloat64[12] p\nuint32 binning_x\nuint32 binning_y\nRegionOfInterest roi",
                   "MSG: sensor_msgs/RegionOfInterest\nuint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify",
                   kHeaderDefinition, kTime})},
      {"sensor_msgs/msg/PointCloud2",
       Definition({"std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\nuint32 point_step\n"
                   "uint32 row_step\nuint8[] data\nbool is_dense",
                   "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\nuint8 INT32=5\n"
                   "uint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count",
                   kHeaderDefinition, kTime})},
      {"geometry_msgs/msg/PoseStamped", Definition({"std_msgs/Header header\nPose pose", kPose, kPoint, kQuaternion, kHeaderDefinition, kTime})},
      {"geometry_msgs/msg/PoseArray", Definition({"std_msgs/Header header\nPose[] poses", kPose, kPoint, kQuaternion, kHeaderDefinition, kTime})},
      {"visualization_msgs/msg/MarkerArray",
       Definition({"Marker[] markers",
                   "MSG: visualization_msgs/Marker\nint32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n"
                   "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\n"
                   "int32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
                   "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n"
                   "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\n"
                   "geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\nstring mesh_resource\n"
                   "bool mesh_use_embedded_materials",
                   kPose, kPoint, kQuaternion, kVector3, kColor, kDuration, kHeaderDefinition, kTime})},
  };
  return definitions;
}

}  // namespace

CdrWriter::CdrWriter() : bytes_{0x00, 0x01, 0x00, 0x00} {}

void CdrWriter::Align(std::size_t size) {
  const std::size_t offset = (bytes_.size() - 4) % size;
  if (offset != 0) bytes_.insert(bytes_.end(), size - offset, 0);
}

void CdrWriter::String(std::string_view text) {
  Write<std::uint32_t>(static_cast<std::uint32_t>(text.size() + 1));
  bytes_.insert(bytes_.end(), text.begin(), text.end());
  bytes_.push_back(0);
}

void CdrWriter::ByteSequence(std::span<const std::uint8_t> data) {
  Write<std::uint32_t>(static_cast<std::uint32_t>(data.size()));
  bytes_.insert(bytes_.end(), data.begin(), data.end());
}

void CdrWriter::Header(const RosHeader& header) {
  const RosTimeNs seconds = header.stamp_ns >= 0 ? header.stamp_ns / 1000000000 : -((-header.stamp_ns + 999999999) / 1000000000);
  Write<std::int32_t>(static_cast<std::int32_t>(seconds));
  Write<std::uint32_t>(static_cast<std::uint32_t>(header.stamp_ns - seconds * 1000000000));
  String(header.frame_id);
}

void CdrWriter::Pose(const Rigid3d& pose) {
  for (int i = 0; i < 3; ++i) Write<double>(pose.translation[i]);
  Write<double>(pose.rotation.x());
  Write<double>(pose.rotation.y());
  Write<double>(pose.rotation.z());
  Write<double>(pose.rotation.w());
}

std::string_view Ros2MessageDefinition(std::string_view type_name) {
  const auto found = Definitions().find(type_name);
  return found == Definitions().end() ? std::string_view() : std::string_view(found->second);
}

std::vector<std::uint8_t> EncodeTfMessage(const std::vector<RosTransform>& transforms) {
  CdrWriter writer;
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(transforms.size()));
  for (const RosTransform& transform : transforms) {
    writer.Header(transform.header);
    writer.String(transform.child_frame_id);
    writer.Pose(transform.parent_from_child);  // Transform has Pose's layout: a Vector3, a Quaternion
  }
  return writer.Finish();
}

std::vector<std::uint8_t> EncodeCompressedImage(const RosHeader& header, std::string_view format,
                                                std::span<const std::uint8_t> data) {
  CdrWriter writer;
  writer.Header(header);
  writer.String(format);
  writer.ByteSequence(data);
  return writer.Finish();
}

std::vector<std::uint8_t> EncodeCameraInfo(const RosHeader& header, const Camera& camera) {
  CdrWriter writer;
  writer.Header(header);
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(camera.height));
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(camera.width));
  writer.String("plumb_bob");
  writer.Write<std::uint32_t>(5);
  for (double value : camera.distortion) writer.Write<double>(value);
  const double k[9] = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
  for (double value : k) writer.Write<double>(value);
  const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (double value : r) writer.Write<double>(value);
  const double p[12] = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
  for (double value : p) writer.Write<double>(value);
  for (int i = 0; i < 6; ++i) writer.Write<std::uint32_t>(0);  // binning, region of interest
  writer.Write<std::uint8_t>(0);                               // do_rectify
  return writer.Finish();
}

std::vector<std::uint8_t> EncodeDepthImage(const RosHeader& header, int width, int height,
                                           std::span<const std::uint16_t> millimetres) {
  CdrWriter writer;
  writer.Header(header);
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(height));
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(width));
  writer.String("16UC1");
  writer.Write<std::uint8_t>(0);
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(2 * width));
  writer.ByteSequence({reinterpret_cast<const std::uint8_t*>(millimetres.data()), millimetres.size() * 2});
  return writer.Finish();
}

std::vector<std::uint8_t> EncodePointCloud(const RosHeader& header, const std::vector<Eigen::Vector3f>& points,
                                           const std::vector<Eigen::Vector3f>& colors, const std::vector<std::uint8_t>& labels) {
  constexpr std::uint32_t kPointStep = 20;
  CdrWriter writer;
  writer.Header(header);
  writer.Write<std::uint32_t>(1);
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(points.size()));
  struct Field {
    const char* name;
    std::uint32_t offset;
    std::uint8_t datatype;
  };
  const Field fields[] = {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"rgb", 12, 7}, {"label", 16, 2}};
  writer.Write<std::uint32_t>(5);
  for (const Field& field : fields) {
    writer.String(field.name);
    writer.Write<std::uint32_t>(field.offset);
    writer.Write<std::uint8_t>(field.datatype);
    writer.Write<std::uint32_t>(1);
  }
  writer.Write<std::uint8_t>(0);  // is_bigendian
  writer.Write<std::uint32_t>(kPointStep);
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(kPointStep * points.size()));
  std::vector<std::uint8_t> data(kPointStep * points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* row = data.data() + kPointStep * i;
    std::memcpy(row, points[i].data(), 12);
    std::uint32_t rgb = 0;
    if (i < colors.size()) {
      for (int c = 0; c < 3; ++c) {
        const float value = std::min(1.0f, std::max(0.0f, colors[i][c]));
        rgb = (rgb << 8) | static_cast<std::uint32_t>(value * 255.0f + 0.5f);
      }
    }
    std::memcpy(row + 12, &rgb, 4);
    row[16] = i < labels.size() ? labels[i] : 0;
  }
  writer.ByteSequence(data);
  writer.Write<std::uint8_t>(1);  // is_dense: no invalid points
  return writer.Finish();
}

std::vector<std::uint8_t> EncodePoseStamped(const RosHeader& header, const Rigid3d& pose) {
  CdrWriter writer;
  writer.Header(header);
  writer.Pose(pose);
  return writer.Finish();
}

std::vector<std::uint8_t> EncodePoseArray(const RosHeader& header, const std::vector<Rigid3d>& poses) {
  CdrWriter writer;
  writer.Header(header);
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(poses.size()));
  for (const Rigid3d& pose : poses) writer.Pose(pose);
  return writer.Finish();
}

std::vector<std::uint8_t> EncodeMarkerArray(const RosHeader& header, const std::vector<RosMarker>& markers) {
  CdrWriter writer;
  writer.Write<std::uint32_t>(static_cast<std::uint32_t>(markers.size()));
  for (const RosMarker& marker : markers) {
    writer.Header(header);
    writer.String(marker.ns);
    writer.Write<std::int32_t>(marker.id);
    writer.Write<std::int32_t>(marker.type);
    writer.Write<std::int32_t>(0);  // ADD
    writer.Pose(marker.pose);
    for (int i = 0; i < 3; ++i) writer.Write<double>(marker.scale[i]);
    for (int i = 0; i < 4; ++i) writer.Write<float>(marker.color[i]);
    writer.Write<std::int32_t>(0);   // lifetime: forever
    writer.Write<std::uint32_t>(0);
    writer.Write<std::uint8_t>(0);   // frame_locked
    writer.Write<std::uint32_t>(0);  // points
    writer.Write<std::uint32_t>(0);  // colors
    writer.String(marker.text);
    writer.String(marker.mesh_resource);
    writer.Write<std::uint8_t>(marker.type == RosMarker::kMeshResource ? 1 : 0);  // mesh_use_embedded_materials
  }
  return writer.Finish();
}

}  // namespace mvf
