// Level 2: touching objects merged into one object, split where their footprint on the table
// narrows.
//
// Two objects that touch become one object when most views show no depth step or concave crease
// between them (primitive_segmentation.h); the views cannot separate them, but their union seen
// from above usually can: the footprint of two touching cans is two discs joined at a point, that
// of two boxes at different yaws two rectangles joined along part of an edge. The object's points
// are projected onto the table into an occupancy grid (cell_m), closed and hole-filled; its
// distance transform has one maximum per convex part, and two parts are separate where the
// lowest distance on the path between their maxima (the neck) is at most saddle_ratio of the
// smaller maximum. Markers: the components of the distance above a level, at the lowest level
// that separates the most parts whose maxima reach min_core_m and level / saddle_ratio; the
// grid's cells go to the markers by a watershed (flooded in order of decreasing distance, so the
// parts meet at the necks). A box whose end abuts a can has no neck (its ridge rises into the
// disc's), but its outline has a notch on either side of the contact: where the distance finds
// no parts, the shortest cut inside the footprint between two notches at least min_notch_m deep
// that leaves two parts reaching min_core_m splits it (the parts flooded as above). The caller
// verifies a split by fitting the parts, and where one solid explains the points as well, by the
// colour step across the parts' border (ColourStep; primitive_shapes.h), so a box, a can, a
// bottle or a lying cylinder, whose footprints have one maximum and no notches, or parts of one
// texture that one solid explains as well, stay whole.
// How it fails: two boxes side by side at the same yaw form one rectangle with no neck and no
// notch (or only the shallow ones where rounded corners meet, which the colours must then
// decide); an object touching another only under an overhang (a lying can against a box's side)
// shows nothing from above; a footprint whose outline lost a bite where no view saw the points
// has a false notch, which only the fits can refuse.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mvf/optim/table_plane.h"
#include "mvf/util/options.h"

namespace mvf {

struct FootprintSplitOptions {
  double cell_m = 0.0025;       // occupancy grid cell, > 0
  int close_cells = 2;          // closing radius of the occupancy (cells), >= 0
  double saddle_ratio = 0.7;    // neck distance over the smaller part's maximum to separate, (0, 1)
  double min_core_m = 0.012;    // a part's maximum distance (its inscribed radius) at least, > 0
  int max_parts = 4;            // [2, 16]
  // Where the distance finds no neck, a cut between two notches of the outline at least this
  // deep (from its convex hull) that leaves two parts reaching min_core_m (0: no cut), >= 0.
  // Blobs and poorly fitting solids only: on any object it cut solids that had lost a bite
  // (primitive_shapes.h's notch_cut_max_score, docs/decisions/2026-12-22-notch-cut-on-blobs-only.md).
  double min_notch_m = 0.005;
  bool Check(std::string* why) const;
};
MVF_DECLARE_OPTIONS_JSON(FootprintSplitOptions);

// Per point, the index of its footprint part in [0, parts), or all zero where the footprint has
// one part. `parts` gets the number of parts (1 when none was split off); `by_notch` (optional)
// whether the parts are the notch cut's.
std::vector<int> SplitFootprint(const std::vector<Eigen::Vector3d>& points, const TablePlane& table,
                                const FootprintSplitOptions& options, int* parts, bool* by_notch = nullptr);

// The colour step across the border between two parts (points with RGB colours in [0, 1]): over
// the points of each part within reach_m of the other, the mean colour difference to the
// nearest point of the other part, over the mean difference to the point of its own part as far
// the other way (its mirror image through the other's point). About 1 where one texture runs
// across the border, higher where two surfaces of different colours meet; 0 where either part
// has no colours or no point within reach.
double ColourStep(const std::vector<Eigen::Vector3d>& points_a, const std::vector<Eigen::Vector3f>& colors_a,
                  const std::vector<Eigen::Vector3d>& points_b, const std::vector<Eigen::Vector3f>& colors_b,
                  double reach_m = 0.006);

}  // namespace mvf
