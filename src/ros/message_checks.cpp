#include "dkff_localization/ros/message_checks.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <exception>

namespace dkff_localization {

CovarianceStatus extractCovariance(const double* cov, int n, const std::vector<int>& indices,
                                   const std::vector<double>& default_variances, core::Matrix& R,
                                   std::string* problem) {
  if (cov[0] == -1.0) return CovarianceStatus::kAbsent;
  const int m = static_cast<int>(indices.size());
  R.resize(m, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) R(i, j) = cov[indices[i] * n + indices[j]];
  }
  if (!R.allFinite()) {
    if (problem) *problem = "covariance is not finite";
    return CovarianceStatus::kInvalid;
  }
  for (int i = 0; i < m; ++i) {
    if (R(i, i) == 0.0) {
      R.row(i).setZero();
      R.col(i).setZero();
      R(i, i) = default_variances.at(i);
    }
  }
  if (!isSymmetricPositiveDefinite(R)) {
    if (problem) *problem = "covariance is not symmetric positive definite";
    return CovarianceStatus::kInvalid;
  }
  R = 0.5 * (R + R.transpose());
  return CovarianceStatus::kValid;
}

namespace {

/// The factorization test of isSymmetricPositiveDefinite in matrices of type M.
template <class M>
bool factorsWell(const core::Matrix& R, double scale) {
  const Eigen::LLT<M> llt(M(0.5 * (R + R.transpose())));
  if (llt.info() != Eigen::Success) return false;
  // A numerically singular matrix passes LLT with a tiny pivot; require a sane condition (the diagonal of L).
  return llt.matrixLLT().diagonal().minCoeff() > 1e-9 * std::sqrt(scale);
}

}  // namespace

bool isSymmetricPositiveDefinite(const core::Matrix& R) {
  if (R.rows() != R.cols() || R.rows() == 0 || !R.allFinite()) return false;
  const double scale = R.cwiseAbs().maxCoeff();
  if (!((R - R.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale)) return false;
  // Every message's covariance is checked: up to 6 x 6 (a twist, a pose) on the stack, no allocation.
  if (R.rows() <= 6) return factorsWell<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>>(R, scale);
  return factorsWell<core::Matrix>(R, scale);
}

std::string normalizeFrame(const std::string& frame_id) {
  return (!frame_id.empty() && frame_id[0] == '/') ? frame_id.substr(1) : frame_id;
}

core::Isometry3 toIsometry(const geometry_msgs::Transform& t) {
  core::Isometry3 T = core::Isometry3::Identity();
  const Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = core::Vector3(t.translation.x, t.translation.y, t.translation.z);
  return T;
}

bool lookupTransform(const tf2::BufferCore& tf, const std::string& target, const std::string& source,
                     const ros::Time& stamp, core::Isometry3& target_T_source, std::string* error) {
  const std::string t = normalizeFrame(target), s = normalizeFrame(source);
  if (t == s) {
    target_T_source.setIdentity();
    return true;
  }
  try {
    const geometry_msgs::TransformStamped msg = tf.lookupTransform(t, s, stamp);
    target_T_source = toIsometry(msg.transform);
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
  if (!target_T_source.matrix().allFinite()) {
    if (error) *error = "transform " + t + " -> " + s + " is not finite";
    return false;
  }
  return true;
}

}  // namespace dkff_localization
