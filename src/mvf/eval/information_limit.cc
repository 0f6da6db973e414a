#include "mvf/eval/information_limit.h"

#include <array>
#include <cmath>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "mvf/geometry/sim3d.h"
#include "mvf/util/check.h"

namespace mvf {

namespace {

// Residual of one frame: the kinematic pose seen from the placed true pose,
// (S T H)^-1 K, as a weighted rotation vector and translation.
struct PlacementCost {
  PlacementCost(const Rigid3d& truth, const Rigid3d& kinematic, double rotation_weight, double translation_weight)
      : truth(truth), kinematic(kinematic), rotation_weight(rotation_weight), translation_weight(translation_weight) {}

  // similarity: [angle-axis (3), translation (3), log scale (1)]; hand_eye: [angle-axis, translation].
  template <typename T>
  bool operator()(const T* similarity, const T* hand_eye, T* residual) const {
    using Matrix3 = Eigen::Matrix<T, 3, 3>;
    using Vector3 = Eigen::Matrix<T, 3, 1>;
    Matrix3 rs, rh;
    ceres::AngleAxisToRotationMatrix(similarity, ceres::ColumnMajorAdapter3x3(rs.data()));
    ceres::AngleAxisToRotationMatrix(hand_eye, ceres::ColumnMajorAdapter3x3(rh.data()));
    const T scale = ceres::exp(similarity[6]);
    const Vector3 ts(similarity[3], similarity[4], similarity[5]), th(hand_eye[3], hand_eye[4], hand_eye[5]);
    const Matrix3 rt = truth.RotationMatrix().cast<T>();
    const Vector3 tt = truth.translation.cast<T>();
    // Placed pose P = S T H: rotation rs rt rh, translation scale rs (rt th + tt) + ts.
    const Matrix3 rp = rs * rt * rh;
    const Vector3 tp = scale * (rs * (rt * th + tt)) + ts;
    // E = P^-1 K.
    const Matrix3 re = rp.transpose() * kinematic.RotationMatrix().cast<T>();
    const Vector3 te = rp.transpose() * (kinematic.translation.cast<T>() - tp);
    T angle_axis[3];
    ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(re.data()), angle_axis);
    for (int k = 0; k < 3; ++k) {
      residual[k] = T(rotation_weight) * angle_axis[k];
      residual[k + 3] = T(translation_weight) * te[k];
    }
    return true;
  }

  Rigid3d truth, kinematic;
  double rotation_weight, translation_weight;
};

}  // namespace

std::vector<Rigid3d> InformationLimitPoses(const std::vector<Rigid3d>& truth, const std::vector<Rigid3d>& kinematic,
                                           const InformationLimitOptions& options,
                                           Rigid3d* kinematic_camera_from_camera) {
  THROW_CHECK(!truth.empty() && truth.size() == kinematic.size());
  THROW_CHECK(options.rotation_sigma_deg > 0 && options.translation_sigma_m > 0);
  std::array<double, 7> similarity{};
  std::array<double, 6> hand_eye{};
  ceres::Problem problem;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlacementCost, 6, 7, 6>(new PlacementCost(
                                 truth[i], kinematic[i], 180 / M_PI / options.rotation_sigma_deg,
                                 1 / options.translation_sigma_m)),
                             nullptr, similarity.data(), hand_eye.data());
  }
  if (!options.estimate_hand_eye) problem.SetParameterBlockConstant(hand_eye.data());
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.logging_type = ceres::SILENT;
  solver.max_num_iterations = 100;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  Sim3d placement;
  placement.scale = std::exp(similarity[6]);
  placement.rotation =
      Rigid3d::FromRotationVector(Eigen::Vector3d(similarity[0], similarity[1], similarity[2]), Eigen::Vector3d::Zero())
          .rotation;
  placement.translation = Eigen::Vector3d(similarity[3], similarity[4], similarity[5]);
  // The placed poses are S T_i; H only explains the offset between them and the priors.
  std::vector<Rigid3d> placed;
  for (const Rigid3d& t : truth) placed.push_back(placement * t);
  if (kinematic_camera_from_camera) {
    *kinematic_camera_from_camera =
        Rigid3d::FromRotationVector(Eigen::Vector3d(hand_eye[0], hand_eye[1], hand_eye[2]),
                                    Eigen::Vector3d(hand_eye[3], hand_eye[4], hand_eye[5]))
            .Inverse();
  }
  return placed;
}

}  // namespace mvf
