// Helpers of the pages that `run` and `eval` write (index.html, report.html).
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "mvf/geometry/point_cloud.h"
#include "mvf/geometry/primitive.h"

namespace mvf {

// The colour of a primitive in every output (primitives.ply, index.html, report.html): cuboids
// orange, cylinders blue. RGB in [0, 1].
Eigen::Vector3f PrimitiveColour(Primitive::Type type);

// Base64 (RFC 4648) of raw bytes, for arrays and pictures embedded in a page.
std::string Base64(std::string_view bytes);

// The box from the 2nd to the 98th percentile of the points along each axis: what a first view
// of a scene frames, without the few stray points. Empty for no points.
Eigen::AlignedBox3f BulkBounds(const PointCloud& cloud);

// What a first view of a scene frames (index.html, report.html): the solids' box (primitives and
// known objects) with a margin of half its extent, or the cloud's bulk when there are no solids.
Eigen::AlignedBox3f SceneFocus(const PointCloud& cloud, const Eigen::AlignedBox3f& solids);

}  // namespace mvf
