#include "mvf/objects/pose_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <tbb/parallel_for.h>

#include "mvf/objects/cuboid_pnp.h"
#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/random.h"
#include "mvf/util/timer.h"

namespace mvf {

MVF_DEFINE_OPTIONS_JSON(PoseFusionOptions, min_keypoints, min_confidence, pnp_sigma_px, pnp_weight_4, instance_radius, max_instances_per_group, max_overlap, min_views, min_view_share, rotation_samples, rotation_sigma, second_translation_samples, second_translation_sigma_m, second_rotation_samples, second_rotation_sigma, resample_sigma_deg, xmeans, robust_loss_px, max_lm_iterations, inlier_threshold_px, symmetry_steps, seed)

bool PoseFusionOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .InRange("min_keypoints", min_keypoints, 4, kNumCuboidKeypoints)
      .InRange("min_confidence", min_confidence, 0.0, 1.0)
      .Greater("pnp_sigma_px", pnp_sigma_px, 0)
      .InRange("pnp_weight_4", pnp_weight_4, 0.0, 1.0)
      .InRange("instance_radius", instance_radius, 0.1, 5.0)
      .InRange("max_instances_per_group", max_instances_per_group, 1, 20)
      .InRange("max_overlap", max_overlap, 0.0, 1.0)
      .InRange("min_views", min_views, 1, 1000)
      .InRange("min_view_share", min_view_share, 0.0, 1.0)
      .InRange("rotation_samples", rotation_samples, 0, 1000)
      .AtLeast("rotation_sigma", rotation_sigma, 0)
      .InRange("second_translation_samples", second_translation_samples, 0, 10000)
      .AtLeast("second_translation_sigma_m", second_translation_sigma_m, 0)
      .InRange("second_rotation_samples", second_rotation_samples, 0, 1000)
      .AtLeast("second_rotation_sigma", second_rotation_sigma, 0)
      .Greater("resample_sigma_deg", resample_sigma_deg, 0)
      .Part("xmeans", xmeans)
      .AtLeast("robust_loss_px", robust_loss_px, 0)
      .InRange("max_lm_iterations", max_lm_iterations, 0, 1000)
      .Greater("inlier_threshold_px", inlier_threshold_px, 0)
      .InRange("symmetry_steps", symmetry_steps, 4, 360);
}

std::string PoseFusionResult::BriefReport() const {
  std::ostringstream out;
  out << objects.size() << " objects from " << num_candidates << " candidates of " << num_detections
      << " detections in " << time_s << " s";
  return out.str();
}

namespace {

struct Candidate {
  int view = 0;
  Rigid3d world_from_object;
  std::array<Eigen::Vector2d, kNumCuboidKeypoints> observed;  // normalised image coordinates
  std::array<double, kNumCuboidKeypoints> confidence{};
  double w_avg = 0, w_pnp = 0, w_resample = 1;
  double Weight(int k) const { return w_resample * w_pnp * w_avg * confidence[k]; }
};

// Per view: what projecting needs.
struct ViewGeometry {
  Rigid3d camera_from_world;
  double fx = 1, fy = 1;
  const Camera* camera = nullptr;
};

// One class's keypoints under each symmetry rotation.
using KeypointSet = std::array<Eigen::Vector3d, kNumCuboidKeypoints>;

double RobustSquared(double squared, double scale) {
  if (scale <= 0) return squared;
  const double c2 = scale * scale;
  return c2 * std::log1p(squared / c2);
}

// Pixel residual of keypoint k of `candidate` for a pose of the object in its camera.
Eigen::Vector2d PixelResidual(const Candidate& candidate, const ViewGeometry& view, const Eigen::Vector3d& p_in_camera,
                              int k) {
  constexpr double kBehind = 1e4;  // pixels; a point behind the camera counts as far off
  if (p_in_camera.z() <= 1e-6) return Eigen::Vector2d(kBehind, kBehind);
  const Eigen::Vector2d normalised = p_in_camera.head<2>() / p_in_camera.z();
  const Eigen::Vector2d d = normalised - candidate.observed[k];
  return Eigen::Vector2d(view.fx * d.x(), view.fy * d.y());
}

// The weighted robust reprojection cost of one candidate's detection for the pose, with the
// symmetry rotation that suits it best (its index in *best_symmetry).
double CandidateCost(const Candidate& candidate, const ViewGeometry& view, const Rigid3d& world_from_object,
                     const std::vector<KeypointSet>& symmetric_keypoints, double robust_px, int* best_symmetry) {
  const Rigid3d camera_from_object = view.camera_from_world * world_from_object;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t s = 0; s < symmetric_keypoints.size(); ++s) {
    double cost = 0;
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      if (candidate.confidence[k] <= 0) continue;
      const Eigen::Vector2d r = PixelResidual(candidate, view, camera_from_object * symmetric_keypoints[s][k], k);
      cost += candidate.Weight(k) * RobustSquared(r.squaredNorm(), robust_px);
    }
    if (cost < best) {
      best = cost;
      if (best_symmetry != nullptr) *best_symmetry = static_cast<int>(s);
    }
  }
  return best;
}

// Unweighted RMS pixel error of a candidate's present keypoints under the pose (best symmetry).
double CandidateRms(const Candidate& candidate, const ViewGeometry& view, const Rigid3d& world_from_object,
                    const std::vector<KeypointSet>& symmetric_keypoints) {
  const Rigid3d camera_from_object = view.camera_from_world * world_from_object;
  double best = std::numeric_limits<double>::infinity();
  for (const KeypointSet& keypoints : symmetric_keypoints) {
    double sum = 0;
    int count = 0;
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      if (candidate.confidence[k] <= 0) continue;
      sum += PixelResidual(candidate, view, camera_from_object * keypoints[k], k).squaredNorm();
      ++count;
    }
    best = std::min(best, std::sqrt(sum / std::max(1, count)));
  }
  return best;
}

double GroupCost(const std::vector<const Candidate*>& group, const std::vector<ViewGeometry>& views,
                 const Rigid3d& world_from_object, const std::vector<KeypointSet>& symmetric_keypoints,
                 double robust_px) {
  double cost = 0;
  for (const Candidate* c : group) {
    cost += CandidateCost(*c, views[c->view], world_from_object, symmetric_keypoints, robust_px, nullptr);
  }
  return cost;
}

// The sample of least cost (evaluated in parallel; ties go to the lower index).
Rigid3d BestSample(const std::vector<Rigid3d>& samples, const std::vector<const Candidate*>& group,
                   const std::vector<ViewGeometry>& views, const std::vector<KeypointSet>& symmetric_keypoints,
                   double robust_px) {
  std::vector<double> costs(samples.size());
  tbb::parallel_for(std::size_t{0}, samples.size(), [&](std::size_t i) {
    costs[i] = GroupCost(group, views, samples[i], symmetric_keypoints, robust_px);
  });
  return samples[std::min_element(costs.begin(), costs.end()) - costs.begin()];
}

Eigen::Quaterniond PerturbRotation(const Eigen::Quaterniond& rotation, double sigma, Rng& rng) {
  const Eigen::Vector3d delta = rng.NormalVector3(sigma);
  const double angle = delta.norm();
  if (angle == 0) return rotation;
  return (rotation * Eigen::Quaterniond(Eigen::AngleAxisd(angle, delta / angle))).normalized();
}

// The rotation vector of R_ref^T R S for the symmetry S that brings R closest to R_ref.
Eigen::Vector3d RelativeRotation(const Eigen::Quaterniond& reference, const Eigen::Quaterniond& rotation,
                                 const std::vector<Eigen::Quaterniond>& symmetries) {
  Eigen::Vector3d best = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  for (const Eigen::Quaterniond& s : symmetries) {
    const Eigen::AngleAxisd relative(reference.conjugate() * rotation * s);
    const Eigen::Vector3d v = relative.angle() * relative.axis();
    if (v.norm() < best.norm()) best = v;
  }
  return best;
}

struct KeypointCost {
  KeypointCost(const Eigen::Vector3d& keypoint, const Rigid3d& camera_from_world, const Eigen::Vector2d& observed,
               double fx, double fy, double sqrt_weight)
      : keypoint(keypoint), camera_from_world(camera_from_world.RotationMatrix()),
        camera_translation(camera_from_world.translation), observed(observed), fx(fx * sqrt_weight),
        fy(fy * sqrt_weight) {}

  template <typename T>
  bool operator()(const T* rotation_vector, const T* translation, T* residual) const {
    const T k[3] = {T(keypoint.x()), T(keypoint.y()), T(keypoint.z())};
    T p[3];
    ceres::AngleAxisRotatePoint(rotation_vector, k, p);
    Eigen::Matrix<T, 3, 1> world(p[0] + translation[0], p[1] + translation[1], p[2] + translation[2]);
    const Eigen::Matrix<T, 3, 1> camera = camera_from_world.cast<T>() * world + camera_translation.cast<T>();
    if (camera.z() <= T(1e-6)) return false;
    residual[0] = T(fx) * (camera.x() / camera.z() - T(observed.x()));
    residual[1] = T(fy) * (camera.y() / camera.z() - T(observed.y()));
    return true;
  }

  Eigen::Vector3d keypoint;
  Eigen::Matrix3d camera_from_world;
  Eigen::Vector3d camera_translation;
  Eigen::Vector2d observed;
  double fx, fy;
};

// Levenberg-Marquardt over every keypoint of the group, each view with its best symmetry at the
// start pose.
Rigid3d RefinePose(const Rigid3d& start, const std::vector<const Candidate*>& group,
                   const std::vector<ViewGeometry>& views, const std::vector<KeypointSet>& symmetric_keypoints,
                   const PoseFusionOptions& options) {
  const Eigen::AngleAxisd start_rotation(start.rotation);
  double rotation_vector[3], translation[3];
  Eigen::Map<Eigen::Vector3d>{rotation_vector} = start_rotation.angle() * start_rotation.axis();
  Eigen::Map<Eigen::Vector3d>{translation} = start.translation;
  ceres::Problem problem;
  for (const Candidate* c : group) {
    int symmetry = 0;
    CandidateCost(*c, views[c->view], start, symmetric_keypoints, options.robust_loss_px, &symmetry);
    for (int k = 0; k < kNumCuboidKeypoints; ++k) {
      const double weight = c->Weight(k);
      if (c->confidence[k] <= 0 || weight <= 0) continue;
      ceres::LossFunction* loss = options.robust_loss_px > 0 ? new ceres::CauchyLoss(options.robust_loss_px) : nullptr;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<KeypointCost, 2, 3, 3>(
                                   new KeypointCost(symmetric_keypoints[symmetry][k], views[c->view].camera_from_world,
                                                    c->observed[k], views[c->view].fx, views[c->view].fy,
                                                    std::sqrt(weight))),
                               loss, rotation_vector, translation);
    }
  }
  if (problem.NumResidualBlocks() == 0) return start;
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_lm_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  const Rigid3d refined = Rigid3d::FromRotationVector(Eigen::Map<Eigen::Vector3d>(rotation_vector),
                                                      Eigen::Map<Eigen::Vector3d>(translation));
  // Keep the start when the solver made things worse (e.g. a failed evaluation).
  return GroupCost(group, views, refined, symmetric_keypoints, options.robust_loss_px) <=
                 GroupCost(group, views, start, symmetric_keypoints, options.robust_loss_px)
             ? refined
             : start;
}

// Candidate poses of one class: PnP per detection and the two weights.
std::vector<Candidate> MakeCandidates(const std::vector<DetectionView>& views, const std::vector<ViewGeometry>& geometry,
                                      const ObjectModel& model, const PoseFusionOptions& options, int* num_detections) {
  std::vector<Candidate> candidates;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const Camera& camera = views[v].camera;
    for (const CuboidDetection& detection : views[v].detections) {
      if (detection.object != model.name) continue;
      ++*num_detections;
      if (detection.NumPresent() < options.min_keypoints) continue;
      Candidate c;
      c.view = static_cast<int>(v);
      c.w_avg = detection.AverageConfidence();
      if (c.w_avg < options.min_confidence) continue;
      const std::optional<Rigid3d> camera_from_object = EstimateCuboidPose(detection, camera, model.keypoints);
      if (!camera_from_object) continue;
      c.world_from_object = views[v].world_from_camera * *camera_from_object;
      for (int k = 0; k < kNumCuboidKeypoints; ++k) {
        c.confidence[k] = detection.confidence[k];
        if (detection.Has(k)) c.observed[k] = camera.PixelToNormalized(detection.keypoints_px[k]);
      }
      // Leave-one-out PnP: how far the reprojected keypoints move.
      const int present = detection.NumPresent();
      if (present <= 4) {
        c.w_pnp = options.pnp_weight_4;
      } else {
        double sum = 0;
        int count = 0;
        for (int leave = 0; leave < kNumCuboidKeypoints; ++leave) {
          if (!detection.Has(leave)) continue;
          const std::optional<Rigid3d> subset_pose =
              EstimateCuboidPose(detection, camera, model.keypoints, kAllCuboidKeypoints & ~(1u << leave));
          if (!subset_pose) continue;
          for (int k = 0; k < kNumCuboidKeypoints; ++k) {
            const Eigen::Vector3d a = *camera_from_object * model.keypoints[k];
            const Eigen::Vector3d b = *subset_pose * model.keypoints[k];
            if (a.z() <= 1e-6 || b.z() <= 1e-6) {
              sum += 1e8;
            } else {
              const Eigen::Vector2d d = a.head<2>() / a.z() - b.head<2>() / b.z();
              sum += std::pow(geometry[v].fx * d.x(), 2) + std::pow(geometry[v].fy * d.y(), 2);
            }
            ++count;
          }
        }
        const double spread2 = count > 0 ? sum / count : 1e8;
        c.w_pnp = std::exp(-spread2 / (2 * options.pnp_sigma_px * options.pnp_sigma_px));
      }
      candidates.push_back(c);
    }
  }
  return candidates;
}

// Greedy grouping by position around the densest candidates (see the header, step 2).
std::vector<std::vector<const Candidate*>> GroupCandidates(const std::vector<Candidate>& candidates,
                                                           const ObjectModel& model, int min_views, double radius) {
  const std::size_t n = candidates.size();
  std::vector<Eigen::Vector3d> centres(n);
  for (std::size_t i = 0; i < n; ++i) centres[i] = candidates[i].world_from_object * model.keypoints[8];
  std::vector<double> density(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if ((centres[i] - centres[j]).norm() < radius) density[i] += candidates[j].w_avg * candidates[j].w_pnp;
    }
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return density[a] > density[b]; });
  std::vector<bool> assigned(n, false);
  std::vector<std::vector<const Candidate*>> groups;
  for (std::size_t seed : order) {
    if (assigned[seed]) continue;
    std::vector<std::size_t> members;
    std::set<int> member_views;
    for (std::size_t j = 0; j < n; ++j) {
      if (!assigned[j] && (centres[j] - centres[seed]).norm() < radius) {
        members.push_back(j);
        member_views.insert(candidates[j].view);
      }
    }
    if (static_cast<int>(member_views.size()) < min_views) {
      assigned[seed] = true;  // an isolated candidate: rejected
      continue;
    }
    std::vector<const Candidate*> group;
    for (std::size_t j : members) {
      assigned[j] = true;
      group.push_back(&candidates[j]);
    }
    groups.push_back(std::move(group));
  }
  return groups;
}

// Steps 3-6 of the header for one group; nullopt when too few views support the result. Adds the
// candidates that support it to `supporters`.
std::optional<FusedObject> FuseGroup(const std::vector<const Candidate*>& group,
                                     const std::vector<ViewGeometry>& views, const ObjectModel& model,
                                     const std::vector<KeypointSet>& symmetric_keypoints,
                                     const std::vector<Eigen::Quaterniond>& symmetries, int min_views,
                                     const PoseFusionOptions& options, Rng& rng,
                                     std::vector<const Candidate*>* supporters) {
  // Weights change in step 4, so the group works on its own copies.
  std::vector<Candidate> members;
  for (const Candidate* c : group) members.push_back(*c);
  std::vector<const Candidate*> pointers;
  for (const Candidate& c : members) pointers.push_back(&c);
  const double robust = options.robust_loss_px;

  // Step 3: rotations sampled about each candidate, positions fixed.
  std::vector<Rigid3d> samples;
  for (const Candidate& c : members) {
    samples.push_back(c.world_from_object);
    for (int s = 0; s < options.rotation_samples; ++s) {
      samples.emplace_back(PerturbRotation(c.world_from_object.rotation, options.rotation_sigma, rng),
                           c.world_from_object.translation);
    }
  }
  Rigid3d best = BestSample(samples, pointers, views, symmetric_keypoints, robust);

  // Step 4: X-means on the rotations relative to R*, and the resampling weights.
  std::vector<Eigen::Vector3d> relative;
  for (const Candidate& c : members) relative.push_back(RelativeRotation(best.rotation, c.world_from_object.rotation, symmetries));
  XMeansOptions xmeans = options.xmeans;
  xmeans.seed = rng.engine()();
  const XMeansResult clusters = XMeans(relative, xmeans);
  const double sigma = options.resample_sigma_deg * M_PI / 180;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const double angle = clusters.centres[clusters.labels[i]].norm();
    members[i].w_resample = std::exp(-angle * angle / (2 * sigma * sigma));
  }

  // Step 5: the candidates again, and translations x rotations about T*.
  samples.clear();
  samples.push_back(best);
  for (const Candidate& c : members) samples.push_back(c.world_from_object);
  std::vector<Eigen::Quaterniond> rotations = {best.rotation};
  for (int r = 0; r < options.second_rotation_samples; ++r) {
    rotations.push_back(PerturbRotation(best.rotation, options.second_rotation_sigma, rng));
  }
  std::vector<Eigen::Vector3d> translations = {best.translation};
  for (int t = 0; t < options.second_translation_samples; ++t) {
    translations.push_back(best.translation + rng.NormalVector3(options.second_translation_sigma_m));
  }
  for (const Eigen::Quaterniond& r : rotations) {
    for (const Eigen::Vector3d& t : translations) samples.emplace_back(r, t);
  }
  best = BestSample(samples, pointers, views, symmetric_keypoints, robust);

  // Step 6: Levenberg-Marquardt; symmetric objects once more with the views' symmetries updated.
  best = RefinePose(best, pointers, views, symmetric_keypoints, options);
  if (symmetric_keypoints.size() > 1) best = RefinePose(best, pointers, views, symmetric_keypoints, options);

  FusedObject object;
  object.name = model.name;
  object.world_from_object = best;
  object.candidates = static_cast<int>(members.size());
  std::set<int> support;
  double squared = 0, score = 0;
  int keypoints = 0;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Candidate& c = members[i];
    const double rms = CandidateRms(c, views[c.view], best, symmetric_keypoints);
    if (rms >= options.inlier_threshold_px) continue;
    supporters->push_back(group[i]);
    support.insert(c.view);
    score += c.w_avg;
    const int present = static_cast<int>(std::count_if(c.confidence.begin(), c.confidence.end(), [](double w) { return w > 0; }));
    squared += rms * rms * present;
    keypoints += present;
  }
  object.views = static_cast<int>(support.size());
  const Eigen::Vector3d centre = best * model.keypoints[8];
  int seeing = 0;
  for (const ViewGeometry& view : views) {
    const Eigen::Vector3d p = view.camera_from_world * centre;
    seeing += p.z() > 0 && view.camera->InImage(view.camera->Project(p)) ? 1 : 0;
  }
  if (object.views < min_views || object.views < options.min_view_share * seeing) return std::nullopt;
  object.score = score / static_cast<double>(members.size());
  object.rms_reprojection_px = std::sqrt(squared / std::max(1, keypoints));
  return object;
}

}  // namespace

PoseFusionResult FusePoses(const std::vector<DetectionView>& views, const std::vector<ObjectModel>& models,
                           const PoseFusionOptions& options) {
  THROW_CHECK_OPTIONS(options);
  const Timer timer;
  PoseFusionResult result;
  std::vector<ViewGeometry> geometry(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    geometry[v].camera_from_world = views[v].world_from_camera.Inverse();
    geometry[v].fx = views[v].camera.fx;
    geometry[v].fy = views[v].camera.fy;
    geometry[v].camera = &views[v].camera;
  }
  const int min_views = std::max(1, std::min<int>(options.min_views, static_cast<int>(views.size())));
  for (std::size_t m = 0; m < models.size(); ++m) {
    const ObjectModel& model = models[m];
    std::vector<Candidate> candidates = MakeCandidates(views, geometry, model, options, &result.num_detections);
    result.num_candidates += static_cast<int>(candidates.size());
    const double radius = std::max(0.02, options.instance_radius * model.cuboid.sizes().maxCoeff());
    const std::vector<Eigen::Quaterniond> symmetries = model.SymmetryRotations(options.symmetry_steps);
    std::vector<KeypointSet> symmetric_keypoints;
    for (const Eigen::Quaterniond& s : symmetries) {
      KeypointSet set;
      for (int k = 0; k < kNumCuboidKeypoints; ++k) set[k] = s * model.keypoints[k];
      symmetric_keypoints.push_back(set);
    }
    std::vector<FusedObject> fused;
    const auto groups = GroupCandidates(candidates, model, min_views, radius);
    for (std::size_t g = 0; g < groups.size(); ++g) {
      // Instances close together share a group: fuse the dominant one, then the candidates that
      // do not support it, while enough views are left.
      std::vector<const Candidate*> remaining = groups[g];
      for (int attempt = 0; attempt < options.max_instances_per_group; ++attempt) {
        std::set<int> remaining_views;
        for (const Candidate* c : remaining) remaining_views.insert(c->view);
        if (static_cast<int>(remaining_views.size()) < min_views) break;
        Rng rng(Rng::DeriveSeed(options.seed, (m * 1000 + g) * 16 + attempt));
        std::vector<const Candidate*> supporters;
        const std::optional<FusedObject> object = FuseGroup(remaining, geometry, model, symmetric_keypoints, symmetries,
                                                            min_views, options, rng, &supporters);
        if (!object) break;
        fused.push_back(*object);
        std::vector<const Candidate*> rest;
        for (const Candidate* c : remaining) {
          if (std::find(supporters.begin(), supporters.end(), c) == supporters.end()) rest.push_back(c);
        }
        remaining = std::move(rest);
      }
    }
    // Solids cannot interpenetrate: of two poses whose cuboids overlap, keep the one more views support.
    std::stable_sort(fused.begin(), fused.end(), [](const FusedObject& a, const FusedObject& b) {
      return a.views != b.views ? a.views > b.views : a.score > b.score;
    });
    std::vector<FusedObject> kept;
    std::vector<Primitive> kept_solids;
    for (const FusedObject& object : fused) {
      const Primitive solid = model.CuboidSolid(object.world_from_object);
      if (OverlapsAny(solid, kept_solids, options.max_overlap)) continue;
      kept.push_back(object);
      kept_solids.push_back(solid);
    }
    std::stable_sort(kept.begin(), kept.end(), [](const FusedObject& a, const FusedObject& b) { return a.score > b.score; });
    result.objects.insert(result.objects.end(), kept.begin(), kept.end());
  }
  result.time_s = timer.ElapsedSeconds();
  return result;
}

}  // namespace mvf
