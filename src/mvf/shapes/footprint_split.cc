#include "mvf/shapes/footprint_split.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <opencv2/imgproc.hpp>

#include "mvf/shapes/region_growing.h"
#include "mvf/util/options_json.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(FootprintSplitOptions, cell_m, close_cells, saddle_ratio, min_core_m, max_parts, min_notch_m)

bool FootprintSplitOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("cell_m", cell_m, 0)
      .AtLeast("close_cells", close_cells, 0)
      .InOpen("saddle_ratio", saddle_ratio, 0.0, 1.0)
      .Greater("min_core_m", min_core_m, 0)
      .InRange("max_parts", max_parts, 2, 16)
      .AtLeast("min_notch_m", min_notch_m, 0);
}

namespace {

// The footprint's largest side in cells above which no split is tried (a 2.5 m blob at 2.5 mm
// cells): no tabletop object is that large, and the grid stays small.
constexpr int kMaxGridCells = 1000;

// Components of `distance` above `level` whose maxima reach `min_peak` (CV_32S labels 1..n, 0
// elsewhere); returns n.
int SignificantCores(const cv::Mat& distance, float level, float min_peak, int max_parts, cv::Mat* markers) {
  cv::Mat above = distance > level;
  cv::Mat labels;
  const int n = cv::connectedComponents(above, labels, 8, CV_32S);
  std::vector<float> peak(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* d = distance.ptr<float>(y);
    for (int x = 0; x < labels.cols; ++x) peak[l[x]] = std::max(peak[l[x]], d[x]);
  }
  std::vector<int> renumber(n, 0);
  int kept = 0;
  for (int c = 1; c < n; ++c) {
    if (peak[c] >= min_peak) renumber[c] = ++kept;
  }
  if (kept < 2 || kept > max_parts) return kept;
  *markers = cv::Mat(labels.size(), CV_32S);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    int* m = markers->ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) m[x] = renumber[l[x]];
  }
  return kept;
}

// Watershed by flooding: the occupied cells go to the markers in order of decreasing distance,
// each to the marker of the neighbour that reached it first, so the parts meet at the necks.
// Written here because OpenCV's watershed orders its flood by the colour difference between
// neighbours, not by the relief's level.
void FloodFromMarkers(const cv::Mat& distance, const cv::Mat& occupancy, cv::Mat* markers) {
  std::priority_queue<std::pair<float, int>> queue;  // (distance, cell index)
  const int w = distance.cols, h = distance.rows;
  int* label = markers->ptr<int>();
  const float* d = distance.ptr<float>();
  const uchar* occupied = occupancy.ptr<uchar>();
  int neighbours[4];
  auto push_neighbours = [&](int i) {
    FourNeighbours(i, w, h, neighbours);
    for (int j : neighbours) {
      if (j >= 0 && occupied[j] && label[j] == 0) queue.emplace(d[j], j);
    }
  };
  for (int i = 0; i < w * h; ++i) {
    if (label[i] > 0) push_neighbours(i);
  }
  while (!queue.empty()) {
    const int i = queue.top().second;
    queue.pop();
    if (label[i] != 0) continue;
    FourNeighbours(i, w, h, neighbours);
    // The neighbour already labelled with the highest distance: the way the flood came.
    float from = -1;
    for (int j : neighbours) {
      if (j >= 0 && label[j] > 0 && d[j] > from) {
        from = d[j];
        label[i] = label[j];
      }
    }
    push_neighbours(i);
  }
}

// The notch cut (see the header): markers 1 and 2 on the two sides of the shortest cut between
// two notches of `outline` (the footprint's largest outer contour, its vertices) at least
// `min_notch` cells deep, the cut inside `occupancy` and both sides reaching `min_core` cells
// from their outline. Returns 2, or 1 where no cut qualifies.
int CutAtNotches(const cv::Mat& occupancy, const std::vector<cv::Point>& outline, float min_notch, float min_core,
                 cv::Mat* markers) {
  // The notches: per edge of the convex hull, the outline's vertex farthest inside it (the
  // distance from the edge is linear along each straight run, so its largest is at a vertex).
  // Walked here over the hull's indices in outline order, because OpenCV's convexityDefects
  // throws ("hull indices are not monotonous") on staircase outlines whose hull runs the other way.
  std::vector<int> hull;
  cv::convexHull(outline, hull, /*clockwise=*/false, /*returnPoints=*/false);
  if (hull.size() < 3) return 1;
  std::sort(hull.begin(), hull.end());
  std::vector<cv::Point> notches;
  const int size = static_cast<int>(outline.size());
  for (std::size_t h = 0; h < hull.size(); ++h) {
    const int from = hull[h], to = hull[(h + 1) % hull.size()];
    const cv::Point2d a = outline[from], edge = cv::Point2d(outline[to]) - a;
    const double edge_length = cv::norm(edge);
    if (edge_length < 1) continue;
    double deepest = 0;
    int at = -1;
    for (int i = (from + 1) % size; i != to; i = (i + 1) % size) {
      const cv::Point2d d = cv::Point2d(outline[i]) - a;
      const double depth = std::abs(edge.x * d.y - edge.y * d.x) / edge_length;
      if (depth > deepest) {
        deepest = depth;
        at = i;
      }
    }
    if (at >= 0 && deepest >= min_notch) notches.push_back(outline[at]);
  }
  double best_length = std::numeric_limits<double>::infinity();
  cv::Mat cut, labels, stats, centroids, distance, sides[2];
  for (std::size_t a = 0; a < notches.size(); ++a) {
    for (std::size_t b = a + 1; b < notches.size(); ++b) {
      const double length = cv::norm(notches[a] - notches[b]);
      if (length >= best_length) continue;
      // Inside: every cell the cut crosses is occupied.
      cv::LineIterator line(occupancy, notches[a], notches[b], 8);
      bool inside = true;
      for (int i = 0; i < line.count && inside; ++i, ++line) inside = **line != 0;
      if (!inside) continue;
      occupancy.copyTo(cut);
      cv::line(cut, notches[a], notches[b], cv::Scalar(0), 3);
      const int n = cv::connectedComponentsWithStats(cut, labels, stats, centroids, 4, CV_32S);
      if (n < 3) continue;
      // The two largest components are the sides; each must reach min_core.
      std::vector<int> order(n - 1);
      for (int c = 1; c < n; ++c) order[c - 1] = c;
      std::sort(order.begin(), order.end(),
                [&](int x, int y) { return stats.at<int>(x, cv::CC_STAT_AREA) > stats.at<int>(y, cv::CC_STAT_AREA); });
      cv::distanceTransform(cut, distance, cv::DIST_L2, cv::DIST_MASK_5);
      bool cores = true;
      for (int side = 0; side < 2 && cores; ++side) {
        sides[side] = labels == order[side];
        double peak = 0;
        cv::minMaxLoc(distance, nullptr, &peak, nullptr, nullptr, sides[side]);
        cores = peak >= min_core;
      }
      if (!cores) continue;
      best_length = length;
      *markers = cv::Mat(labels.size(), CV_32S, cv::Scalar(0));
      markers->setTo(1, sides[0]);
      markers->setTo(2, sides[1]);
    }
  }
  return std::isfinite(best_length) ? 2 : 1;
}

}  // namespace

std::vector<int> SplitFootprint(const std::vector<Eigen::Vector3d>& points, const TablePlane& table,
                                const FootprintSplitOptions& options, int* parts, bool* by_notch) {
  *parts = 1;
  if (by_notch) *by_notch = false;
  std::vector<int> part(points.size(), 0);
  if (points.empty()) return part;
  const Rigid3d table_from_world = table.world_from_table.Inverse();
  std::vector<Eigen::Vector2d> xy(points.size());
  Eigen::Vector2d low = Eigen::Vector2d::Constant(1e30), high = -low;
  for (std::size_t i = 0; i < points.size(); ++i) {
    xy[i] = (table_from_world * points[i]).head<2>();
    low = low.cwiseMin(xy[i]);
    high = high.cwiseMax(xy[i]);
  }
  const double cell = options.cell_m;
  const int pad = options.close_cells + 2;
  const int cols = static_cast<int>(std::ceil((high.x() - low.x()) / cell)) + 1 + 2 * pad;
  const int rows = static_cast<int>(std::ceil((high.y() - low.y()) / cell)) + 1 + 2 * pad;
  if (cols > kMaxGridCells || rows > kMaxGridCells) return part;
  std::vector<cv::Point> cells(points.size());
  cv::Mat occupancy(rows, cols, CV_8U, cv::Scalar(0));
  for (std::size_t i = 0; i < points.size(); ++i) {
    cells[i] = cv::Point(static_cast<int>((xy[i].x() - low.x()) / cell) + pad,
                         static_cast<int>((xy[i].y() - low.y()) / cell) + pad);
    occupancy.at<uchar>(cells[i]) = 255;
  }
  if (options.close_cells > 0) {
    const int size = 2 * options.close_cells + 1;
    cv::morphologyEx(occupancy, occupancy, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {size, size}));
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(occupancy, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  // Holes filled; the outer contours (the notch cut's outlines) stay as they are.
  cv::drawContours(occupancy, contours, -1, cv::Scalar(255), cv::FILLED);
  cv::Mat distance;
  cv::distanceTransform(occupancy, distance, cv::DIST_L2, cv::DIST_MASK_5);
  double max_distance = 0;
  cv::minMaxLoc(distance, nullptr, &max_distance);
  const float min_core = static_cast<float>(options.min_core_m / cell);
  const float ratio = static_cast<float>(options.saddle_ratio);
  if (max_distance < min_core) return part;
  // The level that separates the most significant parts (the lowest such level: the largest markers).
  cv::Mat markers;
  int best = 1;
  for (float level = 0.5f; level <= ratio * max_distance; level += 0.5f) {
    cv::Mat candidate;
    const int n = SignificantCores(distance, level, std::max(min_core, level / ratio), options.max_parts, &candidate);
    if (n > best && n <= options.max_parts) {
      best = n;
      markers = candidate;
    }
  }
  if (best < 2 && options.min_notch_m > 0) {
    const auto largest = std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
      return cv::contourArea(a) < cv::contourArea(b);
    });
    best = CutAtNotches(occupancy, *largest, static_cast<float>(options.min_notch_m / cell), min_core, &markers);
    if (by_notch) *by_notch = best >= 2;
  }
  if (best < 2) return part;
  FloodFromMarkers(distance, occupancy, &markers);
  for (std::size_t i = 0; i < points.size(); ++i) {
    part[i] = std::max(markers.at<int>(cells[i]), 1) - 1;
  }
  *parts = best;
  return part;
}

double ColourStep(const std::vector<Eigen::Vector3d>& points_a, const std::vector<Eigen::Vector3f>& colors_a,
                  const std::vector<Eigen::Vector3d>& points_b, const std::vector<Eigen::Vector3f>& colors_b,
                  double reach_m) {
  if (colors_a.empty() || colors_b.empty()) return 0;
  open3d::geometry::PointCloud cloud_a, cloud_b;
  cloud_a.points_ = points_a;
  cloud_b.points_ = points_b;
  const open3d::geometry::KDTreeFlann tree_a(cloud_a), tree_b(cloud_b);
  const double reach_sq = reach_m * reach_m;
  double across = 0, within = 0;
  auto side = [&](const std::vector<Eigen::Vector3d>& own, const std::vector<Eigen::Vector3f>& own_colors,
                  const open3d::geometry::KDTreeFlann& own_tree, const std::vector<Eigen::Vector3d>& other,
                  const std::vector<Eigen::Vector3f>& other_colors, const open3d::geometry::KDTreeFlann& other_tree) {
    std::vector<int> index(1);
    std::vector<double> distance_sq(1);
    for (std::size_t i = 0; i < own.size(); ++i) {
      if (other_tree.SearchKNN(own[i], 1, index, distance_sq) < 1 || distance_sq[0] > reach_sq) continue;
      const int j = index[0];
      if (own_tree.SearchKNN(Eigen::Vector3d(2 * own[i] - other[j]), 1, index, distance_sq) < 1 ||
          distance_sq[0] > reach_sq) {
        continue;
      }
      across += (own_colors[i] - other_colors[j]).norm();
      within += (own_colors[i] - own_colors[index[0]]).norm();
    }
  };
  side(points_a, colors_a, tree_a, points_b, colors_b, tree_b);
  side(points_b, colors_b, tree_b, points_a, colors_a, tree_a);
  return within > 0 ? across / within : 0;
}

}  // namespace mvf
