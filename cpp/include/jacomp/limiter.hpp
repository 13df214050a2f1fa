// The Lyapunov velocity bound of Sec. IV-B, eq. (14), and a limiter that enforces it.
#pragma once

#include <Eigen/Core>

namespace jacomp
{
  /// The readings of eq. (14) a limiter can enforce (jacomp.limiter.BoundForm).
  enum class BoundForm : int
  {
    DERIVED = 0, ///< eq. (13)'s bound with its algebra corrected: b = k_d q̇_a² / (k_p q_e) - q̇_ref + 2 q̇_a
    PD = 1       ///< jacomp's PD: s = k_p q_e + k_d q̇_a, b = k_d q̇_a² / s - q̇_ref
  };

  /// Scales q̇_c by the largest α in [0, 1] for which the bound holds on every joint
  /// (jacomp.limiter.LyapunovLimiter). K_P, K_D: the joint PD gains, one per joint.
  class LyapunovLimiter
  {
  public:
    /// Throws std::invalid_argument unless the gains are positive and of equal size.
    LyapunovLimiter(const Eigen::VectorXd & K_P, const Eigen::VectorXd & K_D, BoundForm form = BoundForm::DERIVED);
    Eigen::Index size() const { return K_P_.size(); }
    BoundForm form() const { return form_; }
    /// α for q̇_c given q_e = q_d - q_a, q̇_a and q̇_ref (all n).
    double scale(
      const Eigen::Ref<const Eigen::VectorXd> & v_c,
      const Eigen::Ref<const Eigen::VectorXd> & q_e,
      const Eigen::Ref<const Eigen::VectorXd> & v_a,
      const Eigen::Ref<const Eigen::VectorXd> & v_t) const;

  private:
    Eigen::VectorXd K_P_, K_D_;
    BoundForm form_;
  };
} // namespace jacomp
