#include "mvf/recon/plane_sweep.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/vector_clones.h"

namespace mvf {

namespace {

constexpr float kNoCost = 2.0f;  // the cost of a pixel with no valid comparison (1 - NCC is in [0, 2])
// A sweep depth nearer than the table plane's by more than 0.5% is a surface in front of it.
constexpr float kInFrontOfPlane = 1.005f;

// Pixel (x, y) of the reference with inverse depth w maps to source pixel
// (a0 x + a1 y + a2 + b0 w, ...) / (a6 x + a7 y + a8 + b2 w): K_s (R X + t) with X = K_r^-1 (x, y, 1) / w.
struct Warp {
  std::array<float, 9> a;
  std::array<float, 3> b;
};

Warp MakeWarp(const StereoView& reference, const StereoView& source, int level) {
  const Rigid3d source_from_reference = source.world_from_camera.Inverse() * reference.world_from_camera;
  const Eigen::Matrix3d a = source.cameras[level].K() * source_from_reference.rotation.toRotationMatrix() *
                            reference.cameras[level].K().inverse();
  const Eigen::Vector3d b = source.cameras[level].K() * source_from_reference.translation;
  Warp warp;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) warp.a[3 * r + c] = static_cast<float>(a(r, c));
    warp.b[r] = static_cast<float>(b(r));
  }
  return warp;
}

// Per pixel, how far (pixels) one hypothesis step of `spacing` in inverse depth moves the pixel's
// match in the source view of the widest effective baseline: the maximum over `warps` of
// |d(u, v)/dw| * spacing at the inverse depths `inverse_depth`.
cv::Mat StepInPixels(const std::vector<Warp>& warps, const cv::Mat& inverse_depth, float spacing) {
  cv::Mat step = cv::Mat::zeros(inverse_depth.size(), CV_32F);
  for (const Warp& warp : warps) {
    const auto& a = warp.a;
    const auto& b = warp.b;
    for (int y = 0; y < step.rows; ++y) {
      const float* w = inverse_depth.ptr<float>(y);
      float* out = step.ptr<float>(y);
      for (int x = 0; x < step.cols; ++x) {
        const float z = a[6] * x + a[7] * y + a[8] + b[2] * w[x];
        if (z <= 1e-6f) continue;
        const float u = (a[0] * x + a[1] * y + a[2] + b[0] * w[x]) / z;
        const float v = (a[3] * x + a[4] * y + a[5] + b[1] * w[x]) / z;
        const float du = (b[0] - u * b[2]) / z, dv = (b[1] - v * b[2]) / z;
        out[x] = std::max(out[x], std::sqrt(du * du + dv * dv) * spacing);
      }
    }
  }
  return step;
}

// Per pixel of the reference at pyramid `level`, the inverse z-depth where its ray meets the world
// plane n.x + d = 0; 0 where it meets it behind the camera or outside [inverse_far, inverse_near].
cv::Mat PlaneInverseDepth(const Eigen::Vector4d& world_plane, const StereoView& reference, int level,
                          float inverse_far, float inverse_near) {
  // In the camera frame the plane is n_c.X + d_c = 0; X = z K^-1 (x, y, 1) gives
  // 1 / z = -n_c.K^-1 (x, y, 1) / d_c, linear in x and y.
  const Eigen::Matrix3d rotation = reference.world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d n_c = rotation.transpose() * world_plane.head<3>();
  const double d_c = world_plane.head<3>().dot(reference.world_from_camera.translation) + world_plane.w();
  const Camera& camera = reference.cameras[level];
  cv::Mat inverse_depth(camera.height, camera.width, CV_32F, cv::Scalar(0));
  if (std::abs(d_c) < 1e-9) return inverse_depth;
  const Eigen::Vector3d coefficients = -(camera.K().inverse().transpose() * n_c) / d_c;
  for (int y = 0; y < camera.height; ++y) {
    float* row = inverse_depth.ptr<float>(y);
    for (int x = 0; x < camera.width; ++x) {
      const float w = static_cast<float>(coefficients.x() * x + coefficients.y() * y + coefficients.z());
      row[x] = w >= inverse_far && w <= inverse_near ? w : 0.0f;
    }
  }
  return inverse_depth;
}

// Buffers of one stage, allocated once and reused by every hypothesis and view.
struct StageBuffers {
  cv::Mat map_x, map_y, warped;
  // WarpedCost's window sums: one padded row of each image, the horizontal sums of the last 2r+1
  // rows (a ring) of the warped image, its square and its product with the reference, and their
  // vertical sums for one row.
  std::vector<float> padded_w, padded_r, row_sums, window_sums;
};

// Where each reference pixel at inverse depth `inverse_depth` lands in the view of `warp`
// (-1e4 where behind that camera or without a depth).
MVF_VECTOR_CLONES
void WarpMaps(const Warp& warp, const cv::Mat& inverse_depth, cv::Mat& map_x, cv::Mat& map_y) {
  // Locals and restrict-qualified rows: no aliasing, so the loop vectorises.
  const float a0 = warp.a[0], a1 = warp.a[1], a2 = warp.a[2], a3 = warp.a[3], a4 = warp.a[4], a5 = warp.a[5];
  const float a6 = warp.a[6], a7 = warp.a[7], a8 = warp.a[8], b0 = warp.b[0], b1 = warp.b[1], b2 = warp.b[2];
  for (int y = 0; y < inverse_depth.rows; ++y) {
    const float* __restrict w = inverse_depth.ptr<float>(y);
    float* __restrict mx = map_x.ptr<float>(y);
    float* __restrict my = map_y.ptr<float>(y);
    const float fy = static_cast<float>(y);
    const float u0 = a1 * fy + a2, v0 = a4 * fy + a5, z0 = a7 * fy + a8;
    for (int x = 0; x < inverse_depth.cols; ++x) {
      const float fx = static_cast<float>(x);
      const float u = a0 * fx + u0 + b0 * w[x];
      const float v = a3 * fx + v0 + b1 * w[x];
      const float z = a6 * fx + z0 + b2 * w[x];
      const bool in_front = (z > 1e-6f) & (w[x] > 0);
      const float inv_z = 1.0f / (in_front ? z : 1.0f);
      mx[x] = in_front ? u * inv_z : -1e4f;
      my[x] = in_front ? v * inv_z : -1e4f;
    }
  }
}

// BORDER_REFLECT's index (fedcba|abcdef) of i in [0, n), reflected again where a window is wider
// than the image (a coarse level of a small one).
inline int Reflect(int i, int n) {
  while (i < 0 || i >= n) i = i < 0 ? -i - 1 : 2 * n - i - 1;
  return i;
}

// Sums of `taps` neighbours along a padded row of the warped image `w`, of its square and of its
// product with the reference row `r`. Restrict-qualified parameters: the buffers do not overlap,
// so the loops vectorise (as locals GCC cannot tell).
inline void HorizontalSums(const float* __restrict w, const float* __restrict r, int taps, int cols,
                           float* __restrict sum_w, float* __restrict sum_ww, float* __restrict sum_rw) {
  std::fill(sum_w, sum_w + cols, 0.0f);
  std::fill(sum_ww, sum_ww + cols, 0.0f);
  std::fill(sum_rw, sum_rw + cols, 0.0f);
  for (int j = 0; j < taps; ++j) {
    for (int x = 0; x < cols; ++x) {
      const float value = w[x + j];
      sum_w[x] += value;
      sum_ww[x] += value * value;
      sum_rw[x] += value * r[x + j];
    }
  }
}

// Adds one row of the three horizontal sums into the window sums.
inline void AddSums(const float* __restrict w, const float* __restrict ww, const float* __restrict rw, int cols,
                    float* __restrict sum_w, float* __restrict sum_ww, float* __restrict sum_rw) {
  for (int x = 0; x < cols; ++x) {
    sum_w[x] += w[x];
    sum_ww[x] += ww[x];
    sum_rw[x] += rw[x];
  }
}

// 1 - NCC of the (2r+1)^2 windows of the reference and `source` warped at inverse depths
// `inverse_depth` (per pixel). kNoCost where the centre leaves the source image or a window is flat.
// The window means of the warped image, its square and its product with the reference come from
// one pass: horizontal sums of each row into a ring of 2r+1 rows, then the vertical sums and the
// NCC of each row, as three cv::boxFilter calls and two cv::multiply would, with borders reflected
// as BORDER_REFLECT does, but without six whole-image passes through memory (they were a third
// of the stereo's time).
MVF_VECTOR_CLONES
void WarpedCost(const cv::Mat& reference, const cv::Mat& mean_r, const cv::Mat& var_r, const cv::Mat& source,
                const Warp& warp, const cv::Mat& inverse_depth, int radius, StageBuffers& buffers, cv::Mat& cost) {
  const int rows = reference.rows, cols = reference.cols, taps = 2 * radius + 1;
  const float max_x = static_cast<float>(source.cols - 1), max_y = static_cast<float>(source.rows - 1);
  WarpMaps(warp, inverse_depth, buffers.map_x, buffers.map_y);
  cv::remap(source, buffers.warped, buffers.map_x, buffers.map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  const std::size_t stride = static_cast<std::size_t>(cols);
  buffers.padded_w.resize(stride + 2 * radius);
  buffers.padded_r.resize(stride + 2 * radius);
  buffers.row_sums.resize(3 * taps * stride);
  // The ring's slot of image row y: its sums of w, w^2 and r w.
  auto slot = [&](int y, int channel) { return buffers.row_sums.data() + (3 * (y % taps) + channel) * stride; };
  auto add_row = [&](int y) {
    const float* w = buffers.warped.ptr<float>(y);
    const float* r = reference.ptr<float>(y);
    float* __restrict pw = buffers.padded_w.data();
    float* __restrict pr = buffers.padded_r.data();
    std::copy(w, w + cols, pw + radius);
    std::copy(r, r + cols, pr + radius);
    for (int k = 0; k < radius; ++k) {
      pw[k] = w[Reflect(k - radius, cols)];
      pr[k] = r[Reflect(k - radius, cols)];
      pw[cols + radius + k] = w[Reflect(cols + k, cols)];
      pr[cols + radius + k] = r[Reflect(cols + k, cols)];
    }
    HorizontalSums(pw, pr, taps, cols, slot(y, 0), slot(y, 1), slot(y, 2));
  };
  const float normalise = 1.0f / static_cast<float>(taps * taps);
  constexpr float kMinVariance = 1e-5f;
  std::vector<float>& sums = buffers.window_sums;
  sums.resize(3 * stride);
  for (int y = 0, next = 0; y < rows; ++y) {
    for (; next <= std::min(y + radius, rows - 1); ++next) add_row(next);
    float* __restrict mw = sums.data();
    float* __restrict mww = mw + stride;
    float* __restrict mrw = mww + stride;
    std::fill(sums.begin(), sums.end(), 0.0f);
    for (int dy = -radius; dy <= radius; ++dy) {
      const int yy = Reflect(y + dy, rows);
      AddSums(slot(yy, 0), slot(yy, 1), slot(yy, 2), cols, mw, mww, mrw);
    }
    const float* __restrict mx = buffers.map_x.ptr<float>(y);
    const float* __restrict my = buffers.map_y.ptr<float>(y);
    const float* __restrict mr = mean_r.ptr<float>(y);
    const float* __restrict vr = var_r.ptr<float>(y);
    float* __restrict c = cost.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      const float m = mw[x] * normalise;
      const float var_w = mww[x] * normalise - m * m;
      const float covariance = mrw[x] * normalise - mr[x] * m;
      const float ncc = covariance / std::sqrt(std::max(vr[x], kMinVariance) * std::max(var_w, kMinVariance));
      const bool valid = (mx[x] >= 0) & (mx[x] <= max_x) & (my[x] >= 0) & (my[x] <= max_y) & (var_w > kMinVariance);
      c[x] = valid ? 1.0f - std::min(std::max(ncc, -1.0f), 1.0f) : kNoCost;
    }
  }
}

// Mean of the `best` smallest of the per-view costs, per pixel: each view's cost passes through a
// branch-free compare-exchange chain that keeps the `keep` smallest sorted (vectorised over x).
MVF_VECTOR_CLONES
void AggregateBestViews(const std::vector<cv::Mat>& view_costs, int best, std::vector<float>& smallest, cv::Mat& cost) {
  const int views = static_cast<int>(view_costs.size());
  const int keep = std::min(best, views);
  const int cols = cost.cols;
  smallest.resize(static_cast<std::size_t>(keep + 1) * cols);
  float* carry = smallest.data() + static_cast<std::size_t>(keep) * cols;
  for (int y = 0; y < cost.rows; ++y) {
    std::fill(smallest.begin(), smallest.begin() + static_cast<std::size_t>(keep) * cols, kNoCost);
    for (int v = 0; v < views; ++v) {
      const float* row = view_costs[v].ptr<float>(y);
      std::copy(row, row + cols, carry);
      for (int j = 0; j < keep; ++j) {
        float* s = smallest.data() + static_cast<std::size_t>(j) * cols;
        for (int x = 0; x < cols; ++x) {
          const float low = std::min(s[x], carry[x]);
          carry[x] = std::max(s[x], carry[x]);
          s[x] = low;
        }
      }
    }
    float* out = cost.ptr<float>(y);
    std::fill(out, out + cols, 0.0f);
    for (int j = 0; j < keep; ++j) {
      const float* s = smallest.data() + static_cast<std::size_t>(j) * cols;
      for (int x = 0; x < cols; ++x) out[x] += s[x];
    }
    const float scale = 1.0f / keep;
    for (int x = 0; x < cols; ++x) out[x] *= scale;
  }
}

// The geometric-consistency pass's view of one neighbour: its first-pass depth and the warps
// between it and the reference at level 0.
struct GeometricNeighbour {
  const cv::Mat* depth;
  Warp to_neighbour;    // reference pixel and inverse depth -> neighbour pixel
  Warp to_reference;    // neighbour pixel and inverse depth -> reference pixel
};

// Per reference pixel at inverse depth `inverse_depth`: its point projected into the neighbour,
// lifted at the neighbour's depth there and projected back; the distance (pixels) from where it
// started, capped at `max_error` and divided by it. 1 where the neighbour has no depth there.
void GeometricCost(const GeometricNeighbour& neighbour, const cv::Mat& inverse_depth, float max_error,
                   StageBuffers& buffers, cv::Mat& cost) {
  WarpMaps(neighbour.to_neighbour, inverse_depth, buffers.map_x, buffers.map_y);
  cv::remap(*neighbour.depth, buffers.warped, buffers.map_x, buffers.map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  const auto& a = neighbour.to_reference.a;
  const auto& b = neighbour.to_reference.b;
  const float max_squared = max_error * max_error, scale = 1.0f / max_error;
  for (int y = 0; y < inverse_depth.rows; ++y) {
    const float* __restrict u = buffers.map_x.ptr<float>(y);
    const float* __restrict v = buffers.map_y.ptr<float>(y);
    const float* __restrict d = buffers.warped.ptr<float>(y);
    float* __restrict c = cost.ptr<float>(y);
    const float fy = static_cast<float>(y);
    for (int x = 0; x < inverse_depth.cols; ++x) {
      const bool seen = d[x] > 0;
      const float w = 1.0f / (seen ? d[x] : 1.0f);
      const float z = a[6] * u[x] + a[7] * v[x] + a[8] + b[2] * w;
      const float inv_z = 1.0f / (z > 1e-6f ? z : 1.0f);
      const float dx = (a[0] * u[x] + a[1] * v[x] + a[2] + b[0] * w) * inv_z - static_cast<float>(x);
      const float dy = (a[3] * u[x] + a[4] * v[x] + a[5] + b[1] * w) * inv_z - fy;
      const float squared = std::min(dx * dx + dy * dy, max_squared);
      c[x] = seen & (z > 1e-6f) ? std::sqrt(squared) * scale : 1.0f;
    }
  }
}

}  // namespace

StereoView MakeStereoView(const cv::Mat& undistorted_bgr, const Camera& pinhole, const Rigid3d& world_from_camera,
                          int num_levels) {
  THROW_CHECK_MSG(!pinhole.HasDistortion(), << "MakeStereoView needs an undistorted image and camera");
  THROW_CHECK(num_levels >= 1 && undistorted_bgr.type() == CV_8UC3 && undistorted_bgr.cols == pinhole.width &&
              undistorted_bgr.rows == pinhole.height);
  StereoView view;
  view.world_from_camera = world_from_camera;
  cv::Mat gray;
  cv::cvtColor(undistorted_bgr, gray, cv::COLOR_BGR2GRAY);
  view.gray.emplace_back();
  gray.convertTo(view.gray.back(), CV_32F, 1.0 / 255.0);
  view.cameras.push_back(pinhole);
  for (int level = 1; level < num_levels; ++level) {
    const cv::Mat& previous = view.gray.back();
    cv::Mat half;
    cv::resize(previous, half, cv::Size((previous.cols + 1) / 2, (previous.rows + 1) / 2), 0, 0, cv::INTER_AREA);
    view.cameras.push_back(view.cameras.back().Resized(half.cols, half.rows));
    view.gray.push_back(std::move(half));
  }
  return view;
}

MVF_DEFINE_OPTIONS_JSON(PlaneSweepOptions, num_hypotheses, interval_ratios, window_radius, num_best_views, max_cost, min_uniqueness, min_texture, depth_margin, table_hypothesis, table_max_cost, geometric_hypotheses, geometric_weight, geometric_max_error_px, geometric_views, geometric_drops_outliers)

bool PlaneSweepOptions::Check(std::string* why) const {
  OptionChecks checks(why);
  checks.That(!num_hypotheses.empty(), "num_hypotheses", num_hypotheses, "must not be empty")
      .That(interval_ratios.size() == num_hypotheses.size(), "interval_ratios", interval_ratios,
            "must have one ratio per stage of num_hypotheses");
  for (std::size_t s = 0; s < num_hypotheses.size() && s < interval_ratios.size(); ++s) {
    checks.AtLeast("num_hypotheses[" + std::to_string(s) + "]", num_hypotheses[s], 3)
        .Greater("interval_ratios[" + std::to_string(s) + "]", interval_ratios[s], 0);
  }
  return checks.InRange("window_radius", window_radius, 1, 10)
      .InRange("num_best_views", num_best_views, 1, 16)
      .InOpenClosed("max_cost", max_cost, 0.0, 2.0)
      .AtLeast("min_uniqueness", min_uniqueness, 0)
      .AtLeast("min_texture", min_texture, 0)
      .AtLeast("depth_margin", depth_margin, 0)
      .InOpenClosed("table_max_cost", table_max_cost, 0.0, 2.0)
      .AtLeast("geometric_hypotheses", geometric_hypotheses, 3)
      .AtLeast("geometric_weight", geometric_weight, 0)
      .Greater("geometric_max_error_px", geometric_max_error_px, 0)
      .InRange("geometric_views", geometric_views, 1, 16);
}

namespace {

void CheckSweepInputs(const StereoView& reference, const std::vector<const StereoView*>& sources, double min_depth,
                      double max_depth, const PlaneSweepOptions& options) {
  THROW_CHECK_OPTIONS(options);
  THROW_CHECK_MSG(!sources.empty(), << "EstimateDepthMap needs at least one source view");
  THROW_CHECK_MSG(min_depth > 0 && max_depth > min_depth, << "bad depth range " << min_depth << ", " << max_depth);
  const int stages = static_cast<int>(options.num_hypotheses.size());
  THROW_CHECK_MSG(static_cast<int>(reference.gray.size()) >= stages, << "the pyramid has fewer levels than stages");
  for (const StereoView* source : sources) THROW_CHECK(static_cast<int>(source->gray.size()) >= stages);
}

// The cascade when `first_depth` is null; otherwise the geometric-consistency pass: the last
// stage alone around `first_depth`, each hypothesis's cost plus geometric_weight times its
// geometric cost through `neighbours` (the mean of the best geometric_views).
DepthMap Sweep(const StereoView& reference, const std::vector<const StereoView*>& sources, double min_depth,
               double max_depth, const PlaneSweepOptions& options, const std::optional<Eigen::Vector4d>& table_plane,
               const cv::Mat* first_depth, const std::vector<GeometricNeighbour>& neighbours) {
  const int stages = static_cast<int>(options.num_hypotheses.size());
  const bool geometric = first_depth != nullptr;
  const int first_stage = geometric ? stages - 1 : 0;
  const float geometric_weight = static_cast<float>(options.geometric_weight);
  const float geometric_max_error = static_cast<float>(options.geometric_max_error_px);

  const float inverse_near = static_cast<float>(1.0 / (min_depth / (1.0 + options.depth_margin)));
  const float inverse_far = static_cast<float>(1.0 / (max_depth * (1.0 + options.depth_margin)));
  // Stage 0 spans [inverse_far, inverse_near]; `unit` is the finest spacing.
  const float unit = (inverse_near - inverse_far) / (options.num_hypotheses[0] - 1) /
                     static_cast<float>(options.interval_ratios[0]);
  const cv::Size window(2 * options.window_radius + 1, 2 * options.window_radius + 1);

  cv::Mat inverse_depth, best_cost;
  cv::Mat margin;  // per pixel, the smallest uniqueness margin of the coarse stages so far
  std::vector<int> best_index;
  for (int stage = first_stage; stage < stages; ++stage) {
    const int level = stages - 1 - stage;
    const cv::Mat& gray = reference.gray[level];
    const int n = geometric ? options.geometric_hypotheses : options.num_hypotheses[stage];
    const float spacing = unit * static_cast<float>(options.interval_ratios[stage]);
    cv::Mat base;
    if (geometric) {
      cv::divide(1.0, *first_depth, base, CV_32F);  // 0 where there is no depth (OpenCV's x / 0 = 0)
    } else if (stage == 0) {
      base = cv::Mat(gray.size(), CV_32F, cv::Scalar(0.5f * (inverse_near + inverse_far)));
    } else {
      cv::resize(inverse_depth, base, gray.size(), 0, 0, cv::INTER_LINEAR);
    }
    cv::Mat mean_r, var_r;
    cv::boxFilter(gray, mean_r, CV_32F, window, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    cv::boxFilter(gray.mul(gray), var_r, CV_32F, window, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    var_r -= mean_r.mul(mean_r);

    std::vector<Warp> warps;
    for (const StereoView* source : sources) warps.push_back(MakeWarp(reference, *source, level));
    StageBuffers buffers;
    for (cv::Mat* m : {&buffers.map_x, &buffers.map_y}) m->create(gray.size(), CV_32F);
    std::vector<cv::Mat> view_costs(sources.size());
    for (cv::Mat& c : view_costs) c.create(gray.size(), CV_32F);
    // costs: what the winner minimises; photo: the photometric part (the same but for the
    // geometric pass).
    std::vector<cv::Mat> costs(n), photo(geometric ? n : 0);
    std::vector<cv::Mat> geometric_views(neighbours.size());  // empty but for the geometric pass
    for (cv::Mat& c : geometric_views) c.create(gray.size(), CV_32F);
    cv::Mat geometric_cost;
    if (geometric) geometric_cost.create(gray.size(), CV_32F);
    cv::Mat hypothesis;
    std::vector<float> smallest;
    // The cost of the hypothesis `inverse`: photometric into `photometric`, the total into `total`.
    auto evaluate = [&](const cv::Mat& inverse, cv::Mat& photometric, cv::Mat& total) {
      for (std::size_t v = 0; v < sources.size(); ++v) {
        WarpedCost(gray, mean_r, var_r, sources[v]->gray[level], warps[v], inverse, options.window_radius, buffers,
                   view_costs[v]);
      }
      photometric.create(gray.size(), CV_32F);
      AggregateBestViews(view_costs, options.num_best_views, smallest, photometric);
      if (!geometric) return;
      for (std::size_t g = 0; g < neighbours.size(); ++g) {
        GeometricCost(neighbours[g], inverse, geometric_max_error, buffers, geometric_views[g]);
      }
      AggregateBestViews(geometric_views, options.geometric_views, smallest, geometric_cost);
      cv::scaleAdd(geometric_cost, geometric_weight, photometric, total);
    };
    for (int k = 0; k < n; ++k) {
      const float offset = (k - 0.5f * (n - 1)) * spacing;
      cv::add(base, cv::Scalar(offset), hypothesis);
      evaluate(hypothesis, geometric ? photo[k] : costs[k], costs[k]);
    }
    // The last stage's table hypothesis: the plane's inverse depth at every pixel (0 where the
    // ray misses it or leaves the depth range) and its cost.
    cv::Mat plane_inverse_depth, plane_cost, plane_total;
    if (stage + 1 == stages && table_plane && options.table_hypothesis) {
      plane_inverse_depth = PlaneInverseDepth(*table_plane, reference, level, inverse_far, inverse_near);
      evaluate(plane_inverse_depth, plane_cost, plane_total);
      if (!geometric) plane_total = plane_cost;
    }
    cv::Mat stage_margin;
    if (stage == first_stage) {
      stage_margin = cv::Mat(gray.size(), CV_32F, cv::Scalar(kNoCost));
    } else {
      cv::resize(margin, stage_margin, gray.size(), 0, 0, cv::INTER_NEAREST);
    }
    inverse_depth.create(gray.size(), CV_32F);
    best_cost.create(gray.size(), CV_32F);
    best_index.assign(gray.total(), 0);
    // Row by row, hypothesis-major so that the inner loops vectorise: the winner, the best cost
    // away from it (uniqueness), then the parabola through the winner's neighbours.
    std::vector<float> row_best(gray.cols), row_second(gray.cols), row_away(gray.cols);
    const cv::Mat step_px = stage + 1 < stages ? StepInPixels(warps, base, spacing) : cv::Mat();
    std::vector<int> row_index(gray.cols);
    for (int y = 0; y < gray.rows; ++y) {
      std::fill(row_best.begin(), row_best.end(), std::numeric_limits<float>::max());
      std::fill(row_index.begin(), row_index.end(), 0);
      float* __restrict best = row_best.data();
      int* __restrict index = row_index.data();
      for (int k = 0; k < n; ++k) {
        const float* __restrict c = costs[k].ptr<float>(y);
        for (int x = 0; x < gray.cols; ++x) {
          const bool better = c[x] < best[x];
          best[x] = better ? c[x] : best[x];
          index[x] = better ? k : index[x];
        }
      }
      if (stage + 1 < stages) {
        std::fill(row_second.begin(), row_second.end(), kNoCost);
        // "Away" from the winner: more than two steps and at least kAwayPx pixels of disparity
        // in the widest source view, so that the test means the same at any resolution and
        // baseline.
        constexpr float kAwayPx = 2.0f;
        float* __restrict second = row_second.data();
        const float* step = step_px.ptr<float>(y);
        for (int x = 0; x < gray.cols; ++x) row_away[x] = std::max(2.0f, kAwayPx / std::max(step[x], 1e-6f));
        for (int k = 0; k < n; ++k) {
          const float* __restrict c = costs[k].ptr<float>(y);
          for (int x = 0; x < gray.cols; ++x) {
            const bool away = static_cast<float>(std::abs(k - index[x])) > row_away[x];
            second[x] = std::min(second[x], away ? c[x] : kNoCost);
          }
        }
        float* m = stage_margin.ptr<float>(y);
        for (int x = 0; x < gray.cols; ++x) m[x] = std::min(m[x], row_second[x] - row_best[x]);
      }
      const float* b = base.ptr<float>(y);
      float* w = inverse_depth.ptr<float>(y);
      float* bc = best_cost.ptr<float>(y);
      for (int x = 0; x < gray.cols; ++x) {
        const int best = row_index[x];
        float refined = static_cast<float>(best);
        if (best > 0 && best < n - 1) {
          const float c0 = costs[best - 1].ptr<float>(y)[x], c1 = row_best[x], c2 = costs[best + 1].ptr<float>(y)[x];
          const float curvature = c0 - 2 * c1 + c2;
          if (curvature > 1e-6f) refined += std::clamp(0.5f * (c0 - c2) / curvature, -0.5f, 0.5f);
        }
        w[x] = b[x] + (refined - 0.5f * (n - 1)) * spacing;
        bc[x] = row_best[x];
        best_index[y * gray.cols + x] = best;
      }
    }
    margin = stage_margin;
    if (stage + 1 == stages) {
      DepthMap result;
      result.depth = cv::Mat::zeros(gray.size(), CV_32F);
      result.cost = best_cost.clone();
      const float min_variance = static_cast<float>(options.min_texture * options.min_texture);
      for (int y = 0; y < gray.rows; ++y) {
        const float* w = inverse_depth.ptr<float>(y);
        const float* vr = var_r.ptr<float>(y);
        float* d = result.depth.ptr<float>(y);
        float* c = result.cost.ptr<float>(y);
        const float* pw = plane_cost.empty() ? nullptr : plane_inverse_depth.ptr<float>(y);
        const float* pc = plane_cost.empty() ? nullptr : plane_cost.ptr<float>(y);
        const float* pt = plane_cost.empty() ? nullptr : plane_total.ptr<float>(y);
        const float* first = geometric ? first_depth->ptr<float>(y) : nullptr;
        for (int x = 0; x < gray.cols; ++x) {
          const int k = best_index[y * gray.cols + x];
          const bool inside = k > 0 && k < n - 1;
          // The geometric pass gives no pixel a depth the first pass did not (it passed the
          // uniqueness test there). Its winner replaces the first depth where its photometric
          // cost passes; elsewhere the first depth stays, unless the winner lies at the end of
          // the pass's range (the neighbours put the surface beyond it) and such pixels go.
          const bool unique = geometric ? first[x] > 0 : margin.at<float>(y, x) >= options.min_uniqueness;
          const float total = c[x];
          if (geometric) c[x] = photo[k].ptr<float>(y)[x];
          // The table wins where it matches better than the sweep's answer or the sweep has none,
          // but not over a surface the sweep found in front of it (an object standing on it, whose
          // faces the plane's warp may match where they are plain). The plane is a prior, not an
          // ambiguous sweep, so the uniqueness test is not asked.
          const bool sweep = inside && unique && c[x] <= options.max_cost;
          const bool in_front = pc != nullptr && c[x] <= options.max_cost && w[x] > pw[x] * kInFrontOfPlane;
          const bool plane = pc != nullptr && pw[x] > 0 && pc[x] <= options.table_max_cost && !in_front &&
                             (!sweep || pt[x] < total) && (!geometric || first[x] > 0);
          if (vr[x] >= min_variance && plane) {
            d[x] = 1.0f / pw[x];
            c[x] = pc[x];
          } else if (vr[x] >= min_variance && sweep && w[x] > 0) {
            d[x] = 1.0f / w[x];
          } else if (geometric && first[x] > 0 && (inside || !options.geometric_drops_outliers)) {
            d[x] = first[x];
          } else {
            c[x] = kNoCost;
          }
        }
      }
      return result;
    }
  }
  return {};
}

}  // namespace

DepthMap EstimateDepthMap(const StereoView& reference, const std::vector<const StereoView*>& sources,
                          double min_depth, double max_depth, const PlaneSweepOptions& options,
                          const std::optional<Eigen::Vector4d>& table_plane) {
  CheckSweepInputs(reference, sources, min_depth, max_depth, options);
  return Sweep(reference, sources, min_depth, max_depth, options, table_plane, nullptr, {});
}

DepthMap RefineDepthMapGeometric(const StereoView& reference, const std::vector<const StereoView*>& sources,
                                 const cv::Mat& first_depth, const std::vector<DepthNeighbour>& neighbours,
                                 double min_depth, double max_depth, const PlaneSweepOptions& options,
                                 const std::optional<Eigen::Vector4d>& table_plane) {
  CheckSweepInputs(reference, sources, min_depth, max_depth, options);
  THROW_CHECK(first_depth.type() == CV_32F && first_depth.size() == reference.gray[0].size());
  std::vector<GeometricNeighbour> geometric;
  for (const DepthNeighbour& neighbour : neighbours) {
    THROW_CHECK(neighbour.depth->type() == CV_32F && neighbour.depth->size() == neighbour.view->gray[0].size());
    geometric.push_back({neighbour.depth, MakeWarp(reference, *neighbour.view, 0), MakeWarp(*neighbour.view, reference, 0)});
  }
  if (geometric.empty()) return {first_depth.clone(), cv::Mat()};
  return Sweep(reference, sources, min_depth, max_depth, options, table_plane, &first_depth, geometric);
}

}  // namespace mvf
