// scene_model.json: the output of `mvfusion run`, read by planners and `eval`. A contract
// (docs/formats.md): fields may be added, never changed.
#pragma once

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "mvf/geometry/primitive.h"
#include "mvf/geometry/rigid3d.h"
#include "mvf/io/capture.h"

namespace mvf {

inline constexpr const char* kSceneModelFormat = "mvfusion-scene/1";

// What pose refinement made of a frame.
struct FrameRegistration {
  // false: left out of the refinement (unreadable image, one that repeats another's, a view that
  // matches nothing, a pose its images contradict): kept at its kinematic pose and used by no
  // later stage.
  bool registered = true;
  // Its kinematic pose was replaced by a resection from its images (centimetres off, on strong
  // evidence) before the adjustment.
  bool prior_replaced = false;
  std::string note;  // why it was left out, or what was corrected; empty otherwise
  // A registered frame's correction of its kinematic pose by the refinement (its own delta,
  // without the shared hand-eye offset): the angle, the length of the translation, and its size
  // in sigmas of the priors' per-axis accuracy (the larger of rotation and translation). nullopt
  // where the refiner does not say (COLMAP's backend) or the frame was left out.
  struct Correction {
    double rotation_deg = 0, translation_m = 0, sigmas = 0;
  };
  std::optional<Correction> correction;
  // Why a registered frame's refined pose is suspect (empty: it is not): its correction is beyond
  // what the arm's accuracy makes likely, so its images may hold something that is not the scene.
  std::string suspect;
  // Its refined pose's predicted error in the world frame, one sigma per axis: what the priors of
  // all frames fix of where the scan lies (recon/placement_accuracy.h). nullopt where the refiner
  // does not say.
  std::optional<PoseAccuracy> placement;
  // false: a frame between two of a scan's keyframes (recon/scan_keyframes.h), not refined with
  // them: its pose was tracked from theirs, or, where too few of their points followed into it,
  // its kinematic pose corrected as its neighbouring keyframes were (`note` says which). No
  // later stage uses it.
  bool keyframe = true;
};

struct SceneFrame {
  std::string image;
  Rigid3d world_from_camera;  // refined (or kinematic when no level refined it)
  // (min, max) z-depth of the scene in this view, metres, from the sparse points; nullopt if
  // unknown.
  std::optional<std::pair<double, double>> depth_range;
  // Relative path of this frame's fused depth map (16-bit PNG, z-depth in millimetres on the
  // image's own pixel grid, 0 = none); empty when the frame was no stereo reference view.
  std::string depth_map;
  FrameRegistration registration;
};

// The kinematic accuracy Level 1's priors used, where it came from, and the spread of the
// per-frame corrections it found.
// How well Level 1's priors place its refined scan in the world frame (recon/placement_accuracy.h).
struct ScenePlacement {
  PoseAccuracy median;           // the median frame's predicted error per axis, one sigma
  double correlation = 0;        // of consecutive frames' arm errors, as the corrections show it
  double independent_frames = 0;  // what the frames are worth as independent ones
  std::optional<PoseAccuracy> hand_eye;  // the hand-eye offset's predicted error per axis, where estimated
  std::string warning;  // why the placement is no better than the arm's, where it is not; empty otherwise
};

struct ScenePoseAccuracy {
  PoseAccuracy used;
  std::string source;  // "capture" (scene.json pose_accuracy) or "estimated" (from the corrections)
  std::optional<PoseAccuracy> estimated;  // nullopt when too few frames were registered to tell
  std::optional<ScenePlacement> placement;  // nullopt with fewer than 8 frames held by their priors
};

struct ScenePrimitive {
  Primitive shape;
  double score = 0;  // higher is better, in [0, 1]
  int views = 0;     // number of views that voted for it
  std::string points;  // relative path of the PLY of its segmented region; empty if none
};

struct SceneObject {
  std::string name;
  Rigid3d world_from_object;
  double score = 0;  // higher is better, in [0, 1]
  int views = 0;
  // What found it: "keypoints" (the fused per-view detections) or "shape" (the shape detector,
  // objects/shape_detector.h: `views` = depth maps that confirm it).
  std::string detector = "keypoints";
};

struct SceneModel {
  std::vector<SceneFrame> frames;
  std::string point_cloud;  // relative path of the dense cloud; empty without Level 1
  std::string surface_mesh;  // relative path of Level 1's coloured surface mesh; may be empty
  std::optional<Eigen::Vector4d> table_plane;  // (n, d): n.x + d = 0, unit n pointing up
  std::vector<ScenePrimitive> primitives;
  std::vector<SceneObject> objects;
  // Level 2 solids that a Level 3 known object explains: not part of the scene (planners use the
  // object), kept so that the levels can be scored on their own.
  std::vector<ScenePrimitive> explained_primitives;
  std::string sparse_points;  // relative path of the triangulated sparse points (PLY); empty if none
  // Relative path of Level 1's camera mask (PNG, white = scene, black = rigid to the camera or
  // masked by the capture); empty when every pixel is the scene.
  std::string camera_mask;
  // Relative path of the dense cloud with a label per point (table, primitive, known object,
  // none: docs/formats.md); empty without Level 1 and a later level.
  std::string labelled_cloud;
  // Relative path of the grasps of the scene's objects (grasp/grasps_json.h, docs/formats.md);
  // empty without Level 2 or 3.
  std::string grasps;
  // The estimated hand-eye offset: refined world_from_camera = kinematic world_from_camera *
  // per-frame correction * kinematic_camera_from_camera. nullopt when not estimated.
  std::optional<Rigid3d> kinematic_camera_from_camera;
  std::optional<ScenePoseAccuracy> pose_accuracy;  // nullopt without Level 1 (or from a refiner that has none)
  std::vector<int> levels;  // the levels that produced this model (all of their stages ran)
  bool HasLevel(int level) const { return std::find(levels.begin(), levels.end(), level) != levels.end(); }
  std::vector<std::string> stages;  // the stages that ran, e.g. "pose_refinement"
  std::map<std::string, double> timings_s;  // wall seconds per stage
};

// "primitive_NNN": how the exports and the grasps name the model's primitive `index`.
std::string PrimitiveName(std::size_t index);

// How the exports and the grasps name each of `model.objects`: its model's name with whitespace
// as '_' ("object" if empty), "_2", "_3", ... after the second and later instances of one model.
// One list for the MoveIt scene, the URDF, the glTF nodes and the grasps, so that a grasp's
// object is the planning scene's.
std::vector<std::string> ObjectInstanceNames(const SceneModel& model);

// Throws std::runtime_error naming the file, field and problem. When `expected_frames` > 0 the
// frame count must match it (the capture's).
SceneModel ReadSceneModel(const std::filesystem::path& file, std::size_t expected_frames = 0);
void WriteSceneModel(const SceneModel& model, const std::filesystem::path& file);

}  // namespace mvf
