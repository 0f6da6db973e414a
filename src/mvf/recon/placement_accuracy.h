// How well the kinematic priors place a refined scan in the robot's world frame.
//
// The images fix the cameras relative to each other (a few hundredths of a degree), not where the
// scan as a whole lies: a similarity of the world (rotation, translation, scale) moves every camera
// and point without changing one reprojection, and the shared hand-eye offset moves every frame's
// prior residual alike. Those 13 parameters (7 without a hand-eye offset) rest on the frames'
// priors alone, and how firmly depends on how independent the arm's errors are. A real arm's
// joint offsets make neighbouring frames' errors alike (along the path, an AR(1) with correlation
// rho): 60 frames may then hold the evidence of 3 independent ones (N (1 - rho) / (1 + rho)), fewer
// than the parameters they must fix, and the adjustment fits the errors' common part, placing the
// scan worse than the arm placed each frame with no residual to tell (docs/benchmarks.md, Level 1:
// smooth arm errors, seed 3, 6.6 -> 13.6 mm RMS).
//
// The priors' whitened residuals are linearised in those parameters at the adjustment's optimum
// (A, by central differences); rho is estimated from the corrections along the sequence by the
// method of moments (the ratio of lag-1 to lag-0 products that least-squares residuals of AR(1)
// errors have, which the fit itself lowers); the estimate's covariance is the least-squares
// sandwich under it, (A^T A)^-1 A^T Omega A (A^T A)^-1, scaled by the residuals' variance over its
// expectation. The predicted error of each frame is that of the similarity at its camera.
#pragma once

#include <optional>
#include <vector>

#include "mvf/geometry/rigid3d.h"
#include "mvf/io/capture.h"

namespace mvf {

struct PlacementAccuracy {
  double correlation = 0;         // rho: of consecutive frames' arm errors, in [0, 0.99]
  double independent_frames = 0;  // what the frames are worth as independent ones
  // Per frame of the input's `frames`: its pose's predicted error in the world frame, one sigma
  // per axis; and the median over them.
  std::vector<PoseAccuracy> frames;
  PoseAccuracy median;
  // The hand-eye offset's predicted error per axis (zero where it was not estimated).
  PoseAccuracy hand_eye;
};

struct PlacementInput {
  const std::vector<Rigid3d>* kinematic_world_from_camera = nullptr;
  const std::vector<Rigid3d>* world_from_camera = nullptr;  // refined: kinematic * delta * hand_eye
  Rigid3d kinematic_camera_from_camera;
  // The frames held by their kinematic priors, in capture order (at least 8).
  std::vector<int> frames;
  PoseAccuracy prior;  // their per-axis sigmas
  // The hand-eye offset's own prior, where it was estimated.
  std::optional<PoseAccuracy> hand_eye_prior;
};

PlacementAccuracy EstimatePlacementAccuracy(const PlacementInput& input);

}  // namespace mvf
