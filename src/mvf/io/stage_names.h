// The names of the stages of `mvfusion run` and of its bookkeeping timings, defined once: the
// scene model's `stages` and `timings_s` keys (docs/formats.md), the report's and the end-to-end
// benchmark's rows.
#pragma once

namespace mvf::stage_names {

inline constexpr char kValidate[] = "validate";  // reading and checking the capture
// Level 1.
// "pose_refinement" with our pose refiner, "pose_refinement_NAME" with another (level1_stage.cc).
inline constexpr char kPoseRefinement[] = "pose_refinement";
inline constexpr char kStereo[] = "stereo";
inline constexpr char kFusion[] = "fusion";
inline constexpr char kSurfaceMesh[] = "surface_mesh";
inline constexpr char kWriteDense[] = "write_dense";
// Level 2.
inline constexpr char kDepthRefinement[] = "depth_refinement";
inline constexpr char kSegmentation[] = "segmentation";
inline constexpr char kVoting[] = "voting";
inline constexpr char kFitting[] = "fitting";
inline constexpr char kWriteShapes[] = "write_shapes";
// Level 3.
inline constexpr char kDetection[] = "detection";
inline constexpr char kPoseFusion[] = "pose_fusion";
inline constexpr char kShapeDetection[] = "shape_detection";
inline constexpr char kWriteObjects[] = "write_objects";
// The grasps of the integrated scene (scene/grasp_stage.cc).
inline constexpr char kGrasps[] = "grasps";
// The outputs after the levels.
inline constexpr char kWrite[] = "write";

}  // namespace mvf::stage_names
