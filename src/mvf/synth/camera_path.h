// Camera paths of a wrist camera surveying a table: world_from_camera per frame, in capture order.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/rigid3d.h"
#include "mvf/util/options.h"
#include "mvf/util/random.h"

namespace mvf {

struct CameraPathOptions {
  // "arc": a sweep around the objects at varying elevation and distance; "two_heights": the same
  // sweep twice, first near max_elevation_deg and back near min_elevation_deg (vertical
  // baselines between the two); "spiral": one sweep whose elevation climbs from the lowest to
  // the highest while the wrist rolls from -45 to +45 deg about the optical axis (baselines in
  // every image direction); "lawnmower": parallel passes above the table, tilted towards the
  // objects; "room": a walk around the table at standing height (1.3-1.6 m), 0.45 m beyond its
  // edges, the camera turning from the objects out to the walls and back twice on the way, as a
  // handheld scan of a room does (min/max_distance and elevation do not apply; azimuth_span_deg
  // does).
  std::string type = "arc";
  double min_distance = 0.45;  // metres from the look-at target, [0.35, 0.9]
  double max_distance = 0.75;  // metres, [min_distance, 0.9]
  double min_elevation_deg = 30;  // above the table plane, [20, 80]
  double max_elevation_deg = 65;  // [min_elevation_deg, 80]
  double azimuth_span_deg = 220;  // arc only: how far around the objects, (0, 360]
  double look_at_jitter = 0.03;   // metres, standard deviation of the look-at point, [0, 0.2]
  double roll_jitter_deg = 4;     // standard deviation of the roll about the optical axis, [0, 30]
  // The look-at jitter changes smoothly over this many frames (each frame keeps exp(-1 / it) of
  // its predecessor's, fresh jitter keeping the deviation), as a video along an arm's sweep
  // does; 0: independent per frame (a few still photographs along the path). >= 0
  double look_at_smooth_frames = 0;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(CameraPathOptions);

// How far beyond the table's edges the room path walks (metres); the room's cabinets leave room
// for it (synth/layout.h).
inline constexpr double kRoomPathClearance = 0.45;

// `num_frames` poses that look at `target` (with jitter) along a smooth path; the room path walks
// around the table top of `table_half_size` (x, y, metres) centred on the world's origin. The world
// z axis is up.
std::vector<Rigid3d> GenerateCameraPath(const CameraPathOptions& options, int num_frames,
                                        const Eigen::Vector3d& target, const Eigen::Vector2d& table_half_size, Rng& rng);

}  // namespace mvf
