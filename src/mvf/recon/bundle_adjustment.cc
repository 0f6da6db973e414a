#include "mvf/recon/bundle_adjustment.h"

#include <array>
#include <cmath>
#include <memory>

#include <Eigen/Geometry>
#include <ceres/ceres.h>

#include "mvf/util/check.h"
#include "mvf/util/options_json.h"
#include "mvf/util/threads.h"

namespace mvf {

namespace {

// The inverse of a transform stored as [rotation vector r (3), translation t (3)]: x -> R(-r) (x - t).
struct InverseTransform {
  explicit InverseTransform(const double* transform) : r(transform), t(transform + 3) {
    const double angle = r.norm();
    rotation = angle > 0 ? Eigen::AngleAxisd(-angle, r / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  }
  // The derivative of R(-r) (x - t) by r, given x - t: R(-r) Skew(x - t) J_r(-r) (geometry/rigid3d.h).
  Eigen::Matrix3d ByRotation(const Eigen::Vector3d& shifted) const { return rotation * Skew(shifted) * RightJacobianSO3(-r); }

  Eigen::Map<const Eigen::Vector3d> r, t;
  Eigen::Matrix3d rotation;  // R(-r)
};

// The pixel of a track's point in a frame: p_camera = hand_eye^-1 delta^-1 kinematic^-1 X, then the
// camera's projection. Its derivatives are written by hand: Ceres's automatic ones carry Jets of 15
// through every step (adjustment 3.1 -> 2.4 s of a 60-frame scene, the same poses to the digit).
class ReprojectionCost final : public ceres::SizedCostFunction<2, 6, 6, 3> {
 public:
  ReprojectionCost(const Eigen::Vector2d& observed, const Camera& camera, const Rigid3d& kinematic)
      : observed_(observed), camera_(camera) {
    const Rigid3d camera_from_world = kinematic.Inverse();
    rotation_ = camera_from_world.RotationMatrix();
    translation_ = camera_from_world.translation;
  }

  bool Evaluate(const double* const* parameters, double* residuals, double** jacobians) const override {
    const InverseTransform delta(parameters[0]), hand_eye(parameters[1]);
    const Eigen::Vector3d shifted_delta = rotation_ * Eigen::Map<const Eigen::Vector3d>(parameters[2]) + translation_ - delta.t;
    const Eigen::Vector3d corrected = delta.rotation * shifted_delta;
    const Eigen::Vector3d shifted_hand_eye = corrected - hand_eye.t;
    const Eigen::Vector3d p = hand_eye.rotation * shifted_hand_eye;
    if (p.z() <= 1e-6) return false;
    Eigen::Matrix2d pixel_by_normalized;
    const Eigen::Vector2d pixel = camera_.NormalizedToPixel(p.head<2>() / p.z(), jacobians ? &pixel_by_normalized : nullptr);
    residuals[0] = pixel.x() - observed_.x();
    residuals[1] = pixel.y() - observed_.y();
    if (!jacobians) return true;
    Eigen::Matrix<double, 2, 3> normalized_by_p;
    normalized_by_p << 1 / p.z(), 0, -p.x() / (p.z() * p.z()), 0, 1 / p.z(), -p.y() / (p.z() * p.z());
    const Eigen::Matrix<double, 2, 3> by_p = pixel_by_normalized * normalized_by_p;
    const Eigen::Matrix<double, 2, 3> by_corrected = by_p * hand_eye.rotation;
    using Jacobian = Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>>;
    if (jacobians[0]) {
      Jacobian j(jacobians[0]);
      j.leftCols<3>() = by_corrected * delta.ByRotation(shifted_delta);
      j.rightCols<3>() = -by_corrected * delta.rotation;
    }
    if (jacobians[1]) {
      Jacobian j(jacobians[1]);
      j.leftCols<3>() = by_p * hand_eye.ByRotation(shifted_hand_eye);
      j.rightCols<3>() = -by_corrected;
    }
    if (jacobians[2]) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[2]);
      j = by_corrected * delta.rotation * rotation_;
    }
    return true;
  }

 private:
  Eigen::Vector2d observed_;
  const Camera& camera_;
  Eigen::Matrix3d rotation_;  // kinematic camera_from_world
  Eigen::Vector3d translation_;
};

struct PriorCost {
  PriorCost(double rotation_sigma, double translation_sigma)
      : rotation_weight(1 / rotation_sigma), translation_weight(1 / translation_sigma) {}
  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    for (int k = 0; k < 3; ++k) {
      residual[k] = T(rotation_weight) * delta[k];
      residual[k + 3] = T(translation_weight) * delta[k + 3];
    }
    return true;
  }
  double rotation_weight, translation_weight;
};

std::array<double, 6> ToParameters(const Rigid3d& transform) {
  const Eigen::Vector3d r = transform.RotationVector();
  return {r.x(), r.y(), r.z(), transform.translation.x(), transform.translation.y(), transform.translation.z()};
}

Rigid3d FromParameters(const std::array<double, 6>& p) {
  return Rigid3d::FromRotationVector(Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Vector3d(p[3], p[4], p[5]));
}

}  // namespace

MVF_DEFINE_OPTIONS_JSON(BundleAdjustmentOptions, estimate_hand_eye, hand_eye_prior_rotation_deg, hand_eye_prior_translation_m, loss_scale_px, prior_loss_sigmas, max_iterations, num_threads)

bool BundleAdjustmentOptions::Check(std::string* why) const {
  return OptionChecks(why)
      .Greater("hand_eye_prior_rotation_deg", hand_eye_prior_rotation_deg, 0)
      .Greater("hand_eye_prior_translation_m", hand_eye_prior_translation_m, 0)
      .Greater("loss_scale_px", loss_scale_px, 0)
      .Greater("prior_loss_sigmas", prior_loss_sigmas, 0)
      .AtLeast("max_iterations", max_iterations, 1)
      .AtLeast("num_threads", num_threads, 0);
}

BundleAdjustmentResult RunBundleAdjustment(BundleAdjustmentProblem& problem, const BundleAdjustmentOptions& options,
                                           const BundleAdjustmentResult* start) {
  THROW_CHECK_OPTIONS(options);
  const std::size_t num_frames = problem.kinematic_world_from_camera.size();
  THROW_CHECK(problem.cameras.size() == num_frames && problem.keypoints.size() == num_frames);
  THROW_CHECK(problem.points.size() == problem.tracks.size());
  THROW_CHECK(problem.prior.rotation_deg > 0 && problem.prior.translation_m > 0);
  THROW_CHECK(problem.prior_scale.empty() || problem.prior_scale.size() == num_frames);
  THROW_CHECK(start == nullptr || start->deltas.size() == num_frames);
  std::vector<std::array<double, 6>> deltas(num_frames, std::array<double, 6>{});
  std::array<double, 6> hand_eye{};
  if (start) {
    for (std::size_t i = 0; i < num_frames; ++i) deltas[i] = ToParameters(start->deltas[i]);
    hand_eye = ToParameters(start->kinematic_camera_from_camera);
  }

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  // One loss shared by all residuals; the problem deletes it once, when it got any (found by
  // LeakSanitizer: without tracks it was never handed over).
  auto loss_owner = std::make_unique<ceres::HuberLoss>(options.loss_scale_px);
  ceres::LossFunction* loss = loss_owner.get();
  std::vector<ceres::ResidualBlockId> reprojection_blocks;
  for (std::size_t t = 0; t < problem.tracks.size(); ++t) {
    for (const Observation& o : problem.tracks[t].observations) {
      auto cost = std::make_unique<ReprojectionCost>(problem.keypoints[o.frame][o.keypoint], *problem.cameras[o.frame],
                                                     problem.kinematic_world_from_camera[o.frame]);
      // An observation whose point lies behind its camera at the start cannot be evaluated, and
      // one such residual makes Ceres fail the whole solve at its first evaluation (an initial
      // RMS of inf, "Residual and Jacobian evaluation failed"): it is not added.
      const double* start_parameters[3] = {deltas[o.frame].data(), hand_eye.data(), problem.points[t].data()};
      double residual[2];
      if (!cost->Evaluate(start_parameters, residual, nullptr)) continue;
      reprojection_blocks.push_back(
          ceres_problem.AddResidualBlock(cost.release(), loss, deltas[o.frame].data(), hand_eye.data(), problem.points[t].data()));
    }
  }
  if (!reprojection_blocks.empty()) loss_owner.release();
  const double rotation_sigma = problem.prior.rotation_deg * M_PI / 180;
  for (std::size_t i = 0; i < num_frames; ++i) {
    const double scale = problem.prior_scale.empty() ? 1.0 : problem.prior_scale[i];
    ceres_problem.AddParameterBlock(deltas[i].data(), 6);
    ceres_problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 6, 6>(new PriorCost(
                                       scale * rotation_sigma, scale * problem.prior.translation_m)),
                                   new ceres::HuberLoss(options.prior_loss_sigmas), deltas[i].data());
  }
  ceres_problem.AddParameterBlock(hand_eye.data(), 6);
  if (!options.estimate_hand_eye || reprojection_blocks.empty()) {
    ceres_problem.SetParameterBlockConstant(hand_eye.data());
  } else {
    ceres_problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 6, 6>(new PriorCost(
                                       options.hand_eye_prior_rotation_deg * M_PI / 180,
                                       options.hand_eye_prior_translation_m)),
                                   new ceres::CauchyLoss(1.0), hand_eye.data());
  }

  auto rms = [&]() {
    if (reprojection_blocks.empty()) return 0.0;
    ceres::Problem::EvaluateOptions evaluate;
    evaluate.residual_blocks = reprojection_blocks;
    evaluate.apply_loss_function = false;
    std::vector<double> residuals;
    ceres_problem.Evaluate(evaluate, nullptr, &residuals, nullptr, nullptr);
    double sum = 0;
    for (double r : residuals) sum += r * r;
    return std::sqrt(sum / (residuals.size() / 2));
  };
  BundleAdjustmentResult result;
  result.initial_rms_px = rms();
  ceres::Solver::Options solver;
  // The reduced camera system is 6 x (frames + 1) wide and dense (the hand-eye block touches every
  // frame): dense Cholesky up to a few hundred frames (60 frames: adjustment 12.6 -> 10.4 s, same
  // poses), sparse beyond.
  solver.linear_solver_type = num_frames <= 200 ? ceres::DENSE_SCHUR : ceres::SPARSE_SCHUR;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.num_threads > 0 ? options.num_threads : AvailableThreads();
  solver.logging_type = ceres::SILENT;
  solver.parameter_tolerance = 1e-10;
  // From a previous round's result (start) the problem is nearly quadratic: a large first trust
  // region makes LM's first steps Gauss-Newton's. From Ceres's default (1e4) its damping held back
  // the directions that mainly the priors fix, and the later rounds took 6-8 iterations of cost
  // changes under 1e-7 to walk them (120 frames at 1280x720: 3 instead of 7, and 2 instead of 8
  // for the round on the estimated accuracy; the same poses to 0.001 deg / 0.02 mm on the pose
  // benchmark). The function tolerance is Ceres's default (1e-6; it was 1e-8, which added such
  // iterations for the last 0.003 deg along those directions: bundle_adjustment_test).
  // The first round starts at the priors with the outliers in; a large region there is rejected
  // three times before the first step.
  if (start) solver.initial_trust_region_radius = 1e8;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &ceres_problem, &summary);
  result.final_rms_px = rms();
  result.iterations = static_cast<int>(summary.iterations.size());
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.kinematic_camera_from_camera = FromParameters(hand_eye);
  for (std::size_t i = 0; i < num_frames; ++i) {
    result.deltas.push_back(FromParameters(deltas[i]));
    result.world_from_camera.push_back(problem.kinematic_world_from_camera[i] * result.deltas.back() *
                                       result.kinematic_camera_from_camera);
  }
  return result;
}

}  // namespace mvf
