// Level 2, stage 2: per-view segmentation of a refined virtual depth map into primitive instances.
//
// `PrimitiveSegmenter` is the interface a learned network (PS-CNN, docs/references.md) implements:
// a view in, instances out, each a mask with a PS-CNN class and a score. `GeometricSegmenter` is
// the learning-free one built here:
//   1. Back-project every pixel; normals from central differences of the back-projected points.
//   2. Foreground = pixels above the table (height in (min_height_m, max_height_m), foot inside
//      the table hull).
//   3. Region growing over 4-neighbours, split at depth discontinuities (relative depth step) and
//      at concave creases: faces of one convex object meet at convex creases and stay together,
//      two objects meet at a concave crease or a depth jump. Inverse depth is linear in the image
//      along a plane, so its second difference over +-concave_step_px (along rows, columns and
//      both diagonals), relative to its value, is ~0 on faces, negative across convex creases and
//      positive across concave ones; pixels above concave_threshold are creases, which regions do
//      not cross; afterwards each crease pixel joins the neighbouring region nearest in depth.
//      Also creases: pixels between two upward-facing pixels (normals within 30 degrees of the
//      table normal, +-concave_step_px away) whose heights above the table differ by more than
//      max_height_step_m: the step between the tops of two touching objects of different heights,
//      too low to show a crease at the virtual views' resolution. Regions below
//      min_region_share of the image are dropped.
//   4. Class by comparing a cylinder fit and a cuboid fit of the region's points (PrimitiveFit
//      inlier ratios); the score is the winner's ratio.
// How it fails: objects whose tops are level and whose sides touch without a visible concave
// crease (a gap under the virtual depth map's resolution) become one region in that view; a region
// seen from one side only (one flat face) fits a large cylinder about as well as a box, so thin
// views of boxes can be labelled cylinders; small objects under min_region_share vanish; anything
// that is not a cylinder or a cuboid still gets one of the two labels.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mvf/geometry/primitive.h"
#include "mvf/shapes/depth_refinement.h"
#include "mvf/shapes/primitive_fitting.h"
#include "mvf/optim/table_plane.h"
#include "mvf/util/options.h"

namespace mvf {

// PS-CNN's class ids (docs/references.md); only cuboids and cylinders are fitted so far.
enum class PrimitiveClass { kSemisphere = 1, kCuboid = 2, kCylinder = 3, kRing = 4, kStick = 5, kSphere = 6 };
std::string_view PrimitiveClassName(PrimitiveClass label);
// The solid fitted for a class: cuboid, or cylinder (also for sticks); nullopt for the others.
std::optional<Primitive::Type> FittedType(PrimitiveClass label);

struct SegmentedInstance {
  cv::Mat mask;  // CV_8U, 255 = the instance's pixels, the size of the view
  PrimitiveClass label = PrimitiveClass::kCuboid;
  double score = 0;  // confidence, [0, 1], higher is better
  int num_pixels = 0;
};

struct ViewSurfaceOptions {
  int normal_step_px = 2;            // central-difference half width for normals, [1, 10]
  double max_relative_step = 0.025;  // neighbours whose depths differ by more are not one surface, > 0
  // Pixels within this many pixels of a mask's border give no points for fitting: the splat of
  // the virtual depth maps widens silhouettes, so border pixels lie off the surface. [0, 5]
  int border_px = 2;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(ViewSurfaceOptions);

// World-frame points and unit normals (facing the camera) of every pixel of a view: CV_32FC3;
// normals are zero where the neighbourhood has no depth or jumps.
struct ViewSurface {
  cv::Mat points;
  cv::Mat normals;
};
ViewSurface ComputeViewSurface(const VirtualView& view, const ViewSurfaceOptions& options);
// The mask (CV_8U, non-zero inside) eroded by `border_px` (a square structuring element).
cv::Mat MaskInterior(const cv::Mat& mask, int border_px);

class PrimitiveSegmenter {
 public:
  virtual ~PrimitiveSegmenter() = default;
  virtual std::string Name() const = 0;
  // How the surfaces given to Segment are computed (ComputeViewSurface).
  virtual ViewSurfaceOptions Surface() const = 0;
  // The instances of one view; `surface` its points and normals (ComputeViewSurface), `table` as
  // estimated by the depth refinement.
  virtual std::vector<SegmentedInstance> Segment(const VirtualView& view, const ViewSurface& surface,
                                                 const TablePlane& table) const = 0;
};

struct GeometricSegmenterOptions {
  double min_height_m = 0.01;        // foreground: higher above the table than this, > 0
  double max_height_m = 0.5;         // and lower than this
  // How the surfaces given to Segment are computed (Surface()); regions are also
  // split where neighbours' depths jump by more than its max_relative_step.
  ViewSurfaceOptions surface;
  int concave_step_px = 3;           // half width of the second differences, [1, 10]
  double concave_threshold = 0.01;   // relative second difference of inverse depth of a crease, > 0
  double max_height_step_m = 0.004;  // between upward-facing neighbours, > 0
  double min_region_share = 0.001;   // of the view's pixels, [0, 1)
  int max_fit_points = 600;          // the class fits use at most this many points, >= 20
  // The class fits: a tighter inlier threshold than the final fits separates the classes better.
  PrimitiveFitOptions fit{.ransac = {.inlier_threshold = 0.003, .min_iterations = 30, .max_iterations = 150},
                          .inlier_threshold_m = 0.003};
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(GeometricSegmenterOptions);

class GeometricSegmenter final : public PrimitiveSegmenter {
 public:
  explicit GeometricSegmenter(const GeometricSegmenterOptions& options);
  std::string Name() const override { return "geometric"; }
  ViewSurfaceOptions Surface() const override { return options_.surface; }
  std::vector<SegmentedInstance> Segment(const VirtualView& view, const ViewSurface& surface,
                                         const TablePlane& table) const override;

 private:
  GeometricSegmenterOptions options_;
};

}  // namespace mvf
