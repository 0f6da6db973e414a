#include "mvf/synth/camera_path.h"

#include <cmath>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"

namespace mvf {

namespace {


// A smooth random function of t in [0, 1] with values in [-1, 1]: a sum of two sines of random
// phase.
struct SmoothWave {
  explicit SmoothWave(Rng& rng)
      : phase_a(rng.Uniform(0, 2 * M_PI)), phase_b(rng.Uniform(0, 2 * M_PI)), cycles(rng.Uniform(1.0, 2.0)) {}
  double operator()(double t) const {
    return 0.7 * std::sin(2 * M_PI * cycles * t + phase_a) + 0.3 * std::sin(2 * M_PI * 3.1 * cycles * t + phase_b);
  }
  double phase_a, phase_b, cycles;
};

// The look-at jitter along the path: independent per frame, or an AR(1) sequence of the same
// deviation (the same draws, so that `carried` = 0 gives the independent one).
class LookAtJitter {
 public:
  LookAtJitter(double sigma, double smooth_frames)
      : sigma_(sigma), carried_(smooth_frames > 0 ? std::exp(-1 / smooth_frames) : 0) {}
  Eigen::Vector3d Next(Rng& rng) {
    const Eigen::Vector3d fresh = rng.NormalVector3(sigma_);
    current_ = first_ ? fresh : Eigen::Vector3d(carried_ * current_ + std::sqrt(1 - carried_ * carried_) * fresh);
    first_ = false;
    return current_;
  }

 private:
  double sigma_, carried_;
  bool first_ = true;
  Eigen::Vector3d current_ = Eigen::Vector3d::Zero();
};

Rigid3d Look(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll, Rng& rng,
             LookAtJitter& jitter) {
  const Eigen::Vector3d jittered = target + jitter.Next(rng);
  const Rigid3d world_from_camera = LookAt(eye, jittered, Eigen::Vector3d::UnitZ());
  return world_from_camera * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ())),
                                     Eigen::Vector3d::Zero());
}

// The room walk: eyes on an ellipse 0.45 m beyond the table's edges; the view turns about the
// vertical from the objects (inward) through the walking direction to the wall behind (outward)
// and back, twice along the path, lifting from looking down at the table to looking level at the
// walls.
std::vector<Rigid3d> RoomPath(const CameraPathOptions& options, int num_frames, const Eigen::Vector3d& target,
                              const Eigen::Vector2d& table_half_size, Rng& rng, LookAtJitter& jitter) {
  const SmoothWave height_wave(rng), roll_wave(rng);
  const Eigen::Vector2d radii = table_half_size + Eigen::Vector2d::Constant(kRoomPathClearance);
  const double start = rng.Uniform(-M_PI, M_PI), span = options.azimuth_span_deg * kDegToRad;
  std::vector<Rigid3d> poses;
  poses.reserve(num_frames);
  for (int i = 0; i < num_frames; ++i) {
    const double t = num_frames > 1 ? static_cast<double>(i) / (num_frames - 1) : 0.5;
    const double azimuth = start + span * t;
    const Eigen::Vector3d eye(radii.x() * std::cos(azimuth), radii.y() * std::sin(azimuth), 1.45 + 0.15 * height_wave(t));
    const double outward = 0.5 - 0.5 * std::cos(4 * M_PI * t);  // 0: the objects, 1: the wall behind
    const Eigen::Vector3d inward = target - eye;
    const double inward_yaw = std::atan2(inward.y(), inward.x());
    const double inward_pitch = std::atan2(inward.z(), inward.head<2>().norm());
    const double yaw = inward_yaw + M_PI * outward, pitch = (1 - outward) * inward_pitch - outward * 5 * kDegToRad;
    const double reach = (1 - outward) * inward.norm() + outward * 1.0;
    const Eigen::Vector3d looked = eye + reach * Eigen::Vector3d(std::cos(pitch) * std::cos(yaw),
                                                                 std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    poses.push_back(Look(eye, looked, options.roll_jitter_deg * kDegToRad * roll_wave(t), rng, jitter));
  }
  return poses;
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(CameraPathOptions, type, min_distance, max_distance, min_elevation_deg, max_elevation_deg, azimuth_span_deg, look_at_jitter, roll_jitter_deg, look_at_smooth_frames)

bool CameraPathOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .That(type == "arc" || type == "two_heights" || type == "spiral" || type == "lawnmower" || type == "room", "type",
            type, "must be \"arc\", \"two_heights\", \"spiral\", \"lawnmower\" or \"room\"")
      .AtLeast("min_distance", min_distance, 0.35)
      .AtLeast("max_distance", max_distance, min_distance)
      .AtMost("max_distance", max_distance, 0.9)
      .AtLeast("min_elevation_deg", min_elevation_deg, 20)
      .AtLeast("max_elevation_deg", max_elevation_deg, min_elevation_deg)
      .AtMost("max_elevation_deg", max_elevation_deg, 80)
      .InOpenClosed("azimuth_span_deg", azimuth_span_deg, 0.0, 360.0)
      .InRange("look_at_jitter", look_at_jitter, 0.0, 0.2)
      .InRange("roll_jitter_deg", roll_jitter_deg, 0.0, 30.0)
      .AtLeast("look_at_smooth_frames", look_at_smooth_frames, 0.0);
}

std::vector<Rigid3d> GenerateCameraPath(const CameraPathOptions& options, int num_frames,
                                        const Eigen::Vector3d& target, const Eigen::Vector2d& table_half_size, Rng& rng) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK(num_frames >= 1);
  const SmoothWave elevation_wave(rng), distance_wave(rng), roll_wave(rng);
  const double mid_elevation = 0.5 * (options.min_elevation_deg + options.max_elevation_deg) * kDegToRad;
  const double elevation_amplitude = 0.5 * (options.max_elevation_deg - options.min_elevation_deg) * kDegToRad;
  const double mid_distance = 0.5 * (options.min_distance + options.max_distance);
  const double distance_amplitude = 0.5 * (options.max_distance - options.min_distance);
  const double roll_amplitude = options.roll_jitter_deg * kDegToRad;
  LookAtJitter jitter(options.look_at_jitter, options.look_at_smooth_frames);
  std::vector<Rigid3d> poses;
  poses.reserve(num_frames);
  if (options.type == "room") return RoomPath(options, num_frames, target, table_half_size, rng, jitter);
  if (options.type != "lawnmower") {
    const double start = rng.Uniform(-M_PI, M_PI);
    const double span = options.azimuth_span_deg * kDegToRad;
    for (int i = 0; i < num_frames; ++i) {
      const double t = num_frames > 1 ? static_cast<double>(i) / (num_frames - 1) : 0.5;
      double azimuth = start + span * t, elevation = mid_elevation + elevation_amplitude * elevation_wave(t);
      double roll = roll_amplitude * roll_wave(t);
      if (options.type == "two_heights") {
        // Out on the upper arc, back on the lower one, each within a fifth of the elevation range
        // of its end.
        const bool upper = 2 * i < num_frames;
        const double u = upper ? 2 * t : 2 * t - 1;  // [0, 1] along each arc
        azimuth = start + span * (upper ? u : 1 - u);
        const double sign = upper ? 1.0 : -1.0;
        elevation = mid_elevation + sign * elevation_amplitude * (0.8 + 0.2 * elevation_wave(t));
      } else if (options.type == "spiral") {
        elevation = options.min_elevation_deg * kDegToRad + 2 * elevation_amplitude * t;
        roll += (-45 + 90 * t) * kDegToRad;
      }
      const double distance = mid_distance + distance_amplitude * distance_wave(t);
      const Eigen::Vector3d eye =
          target + distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                              std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      poses.push_back(Look(eye, target, roll, rng, jitter));
    }
    return poses;
  }
  // Lawnmower: passes along x at a few y offsets, at a height that keeps the distance in range;
  // each camera is tilted towards the target, so the elevation follows from the geometry.
  const int passes = 3;
  const double height = mid_distance * std::sin(mid_elevation);
  const double half_length = 0.3, y_spacing = 0.18;
  const double yaw = rng.Uniform(-M_PI, M_PI);
  const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  for (int i = 0; i < num_frames; ++i) {
    const double s = num_frames > 1 ? static_cast<double>(i) / (num_frames - 1) * passes : 0.5;
    const int pass = std::min(passes - 1, static_cast<int>(s));
    const double along = s - pass;  // [0, 1) within this pass
    const double x = (pass % 2 == 0 ? -1 : 1) * half_length * (2 * along - 1);
    const double y = (pass - (passes - 1) / 2.0) * y_spacing - 0.35;  // behind the objects, looking over
    const Eigen::Vector2d xy = rotation * Eigen::Vector2d(x, y);
    const Eigen::Vector3d eye = target + Eigen::Vector3d(xy.x(), xy.y(), height + 0.03 * distance_wave(s / passes));
    poses.push_back(Look(eye, target, roll_amplitude * roll_wave(s / passes), rng, jitter));
  }
  return poses;
}

}  // namespace mvf
