// The moments and the sandwich are written out here: they are a few 13-column products over the
// frames' residuals (O(N), Omega applied as AR(1) recursions, never formed), which no library
// offers for this model (Ceres's covariance assumes independent residuals, the case this is for
// telling apart from).
#include "mvf/recon/placement_accuracy.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "mvf/util/check.h"

namespace mvf {

namespace {

// The residual vector is 6 blocks of N (one per component of the corrections: rotation x, y, z
// in rotation sigmas, translation x, y, z in translation sigmas; frames in order), then the
// hand-eye prior's 6 rows where it was estimated.
class Residuals {
 public:
  explicit Residuals(const PlacementInput& input)
      : input_(input), n_(static_cast<int>(input.frames.size())), hand_eye_(input.hand_eye_prior.has_value()) {
    centre_.setZero();
    for (const int f : input.frames) centre_ += (*input.world_from_camera)[f].translation;
    centre_ /= n_;
    // The adjustment's hand-eye prior has a Cauchy loss (recon/bundle_adjustment.cc): at the
    // estimate it weighs as a Gaussian one of sigmas sqrt(1 + s) times wider, s its squared norm.
    if (hand_eye_) {
      hand_eye_weight_ = 1 / std::sqrt(1 + HandEyeResidual(input.kinematic_camera_from_camera).squaredNorm());
    }
  }

  int Rows() const { return 6 * n_ + (hand_eye_ ? 6 : 0); }
  int Parameters() const { return hand_eye_ ? 13 : 7; }
  int Frames() const { return n_; }
  const Eigen::Vector3d& Centre() const { return centre_; }

  // At the parameters p: the world rotated by p[0..2] (rotation vector) about the cameras' centre,
  // scaled by exp(p[6]) about it and moved by p[3..5]; the hand-eye offset's parameters (rotation
  // vector, translation: the adjustment's) moved by p[7..12].
  Eigen::VectorXd At(const Eigen::VectorXd& p) const {
    const Eigen::Quaterniond rotation(Rigid3d::FromRotationVector(p.head<3>(), Eigen::Vector3d::Zero()).rotation);
    const double scale = std::exp(p[6]);
    const Rigid3d& nominal = input_.kinematic_camera_from_camera;
    Rigid3d hand_eye = nominal;
    if (hand_eye_) {
      hand_eye = Rigid3d::FromRotationVector(nominal.RotationVector() + p.segment<3>(7), nominal.translation + p.tail<3>());
    }
    const Rigid3d eye_inverse = hand_eye.Inverse();
    const double rotation_sigma = input_.prior.rotation_deg * kDegToRad, translation_sigma = input_.prior.translation_m;
    Eigen::VectorXd r(Rows());
    for (int k = 0; k < n_; ++k) {
      const int f = input_.frames[k];
      const Rigid3d& camera = (*input_.world_from_camera)[f];
      const Rigid3d moved(rotation * camera.rotation, centre_ + scale * (rotation * (camera.translation - centre_)) + p.segment<3>(3));
      const Rigid3d delta = (*input_.kinematic_world_from_camera)[f].Inverse() * moved * eye_inverse;
      const Eigen::Vector3d rotation_vector = delta.RotationVector();
      for (int c = 0; c < 3; ++c) {
        r[c * n_ + k] = rotation_vector[c] / rotation_sigma;
        r[(3 + c) * n_ + k] = delta.translation[c] / translation_sigma;
      }
    }
    if (hand_eye_) r.tail<6>() = hand_eye_weight_ * HandEyeResidual(hand_eye);
    return r;
  }

  // The hand-eye prior's residual, in its sigmas.
  Eigen::Matrix<double, 6, 1> HandEyeResidual(const Rigid3d& hand_eye) const {
    Eigen::Matrix<double, 6, 1> r;
    r << hand_eye.RotationVector() / (input_.hand_eye_prior->rotation_deg * kDegToRad),
        hand_eye.translation / input_.hand_eye_prior->translation_m;
    return r;
  }

  // dr/dp at p = 0, by central differences.
  Eigen::MatrixXd Jacobian() const {
    constexpr double kStep = 1e-6;
    Eigen::MatrixXd a(Rows(), Parameters());
    for (int j = 0; j < Parameters(); ++j) {
      Eigen::VectorXd step = Eigen::VectorXd::Zero(13);
      step[j] = kStep;
      a.col(j) = (At(step) - At(-step)) / (2 * kStep);
    }
    return a;
  }

  // Omega x: within each component's block, sum_l rho^|k-l| x_l (two first-order recursions);
  // the hand-eye rows are independent of the frames.
  Eigen::MatrixXd Correlate(const Eigen::MatrixXd& x, double rho) const {
    Eigen::MatrixXd y = x;
    for (int c = 0; c < 6; ++c) {
      const int begin = c * n_;
      Eigen::RowVectorXd forward = x.row(begin), backward = x.row(begin + n_ - 1);
      for (int k = 1; k < n_; ++k) {
        forward = x.row(begin + k) + rho * forward;
        y.row(begin + k) += forward - x.row(begin + k);
      }
      for (int k = n_ - 2; k >= 0; --k) {
        backward = x.row(begin + k) + rho * backward;
        y.row(begin + k) += backward - x.row(begin + k);
      }
    }
    return y;
  }

  // L x (the next frame's row in the same block; 0 at a block's end and for the hand-eye rows),
  // and L^T x (the previous frame's), so that r^T L r sums the products of consecutive frames.
  Eigen::MatrixXd Shift(const Eigen::MatrixXd& x, bool to_previous) const {
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(x.rows(), x.cols());
    for (int c = 0; c < 6; ++c) {
      const int begin = c * n_;
      if (to_previous) {
        y.middleRows(begin + 1, n_ - 1) = x.middleRows(begin, n_ - 1);
      } else {
        y.middleRows(begin, n_ - 1) = x.middleRows(begin + 1, n_ - 1);
      }
    }
    return y;
  }

 private:
  const PlacementInput& input_;
  const int n_;
  const bool hand_eye_;
  Eigen::Vector3d centre_;
  double hand_eye_weight_ = 1;  // on the hand-eye prior's rows
};

}  // namespace

PlacementAccuracy EstimatePlacementAccuracy(const PlacementInput& input) {
  THROW_CHECK(input.kinematic_world_from_camera && input.world_from_camera && input.frames.size() >= 8);
  THROW_CHECK(input.prior.rotation_deg > 0 && input.prior.translation_m > 0);
  const Residuals model(input);
  const int n = model.Frames();
  const Eigen::VectorXd r = model.At(Eigen::VectorXd::Zero(13));
  const Eigen::MatrixXd a = model.Jacobian();
  const Eigen::MatrixXd g = (a.transpose() * a).inverse();
  const Eigen::MatrixXd next = model.Shift(a, false), previous = model.Shift(a, true);
  const Eigen::MatrixXd a_next = a.transpose() * next;

  // The lag-1 ratio least-squares residuals have in expectation under AR(1) errors of
  // correlation rho: tr(L M Omega M) / tr(M Omega), M = I - A G A^T.
  // tr(M Omega) = rows - tr(G A^T Omega A) is also the expected square of the residuals.
  const auto expected_square = [&](const Eigen::MatrixXd& a_omega_a) { return model.Rows() - (g * a_omega_a).trace(); };
  auto expected_ratio = [&](double rho) {
    const Eigen::MatrixXd omega_a = model.Correlate(a, rho);
    const Eigen::MatrixXd a_omega_a = a.transpose() * omega_a;
    const double lag = 6 * (n - 1) * rho - (g * omega_a.transpose() * next).trace() -
                       (g * previous.transpose() * omega_a).trace() + (g * a_omega_a * g * a_next).trace();
    return lag / expected_square(a_omega_a);
  };
  // The ratio rises with rho up to near 1, where the fit takes up the errors' common part and it
  // falls again: rho is where it meets the observed ratio on its rising branch (in steps of 0.01,
  // interpolated), or the branch's top where the observed ratio is beyond it.
  const double observed = r.dot(model.Shift(r, false).col(0)) / r.squaredNorm();
  double rho = 0, previous_ratio = expected_ratio(0);
  if (observed > previous_ratio) {
    for (int step = 1; step <= 99; ++step) {
      const double candidate = step / 100.0, ratio = expected_ratio(candidate);
      if (ratio < previous_ratio) break;
      if (ratio >= observed) {
        rho = candidate - 0.01 * (ratio - observed) / (ratio - previous_ratio);
        break;
      }
      rho = candidate;
      previous_ratio = ratio;
    }
  }

  // The residuals' variance against its expectation under the priors' sigmas (1 where they are
  // the arm's), and the sandwich.
  const Eigen::MatrixXd a_omega_a = a.transpose() * model.Correlate(a, rho);
  const double variance = r.squaredNorm() / expected_square(a_omega_a);
  const Eigen::MatrixXd covariance = variance * g * a_omega_a * g;

  PlacementAccuracy result;
  result.correlation = rho;
  result.independent_frames = n * (1 - rho) / (1 + rho);
  const Eigen::Matrix3d rotation = covariance.topLeftCorner<3, 3>();
  const double rotation_deg = std::sqrt(rotation.trace() / 3) / kDegToRad;
  std::vector<double> translations;
  for (const int f : input.frames) {
    // d(centre) = -[c]x d(omega) + d(tau) + c d(s), c the camera's centre from the scan's.
    const Eigen::Vector3d c = (*input.world_from_camera)[f].translation - model.Centre();
    Eigen::Matrix<double, 3, 7> b;
    b << -Skew(c), Eigen::Matrix3d::Identity(), c;
    const Eigen::Matrix3d position = b * covariance.topLeftCorner<7, 7>() * b.transpose();
    result.frames.push_back({rotation_deg, std::sqrt(position.trace() / 3)});
    translations.push_back(result.frames.back().translation_m);
  }
  std::nth_element(translations.begin(), translations.begin() + translations.size() / 2, translations.end());
  result.median = {rotation_deg, translations[translations.size() / 2]};
  if (input.hand_eye_prior) {
    result.hand_eye = {std::sqrt(covariance.block<3, 3>(7, 7).trace() / 3) / kDegToRad,
                       std::sqrt(covariance.block<3, 3>(10, 10).trace() / 3)};
  }
  return result;
}

}  // namespace mvf
