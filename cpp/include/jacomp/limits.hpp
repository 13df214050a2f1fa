// Joint limits in the online path: the command q_d, q̇_d stays within the robot's URDF limits.
#pragma once

#include <cmath>

#include <pinocchio/multibody.hpp>

#include "jacomp/stack.hpp"

namespace jacomp
{
  /// How far (rad, m) q_t may be beyond a position limit (jacomp.limits.REFERENCE_TOLERANCE).
  constexpr double REFERENCE_TOLERANCE = 1e-6;

  enum class LimitPolicy : int
  {
    SCALE = 0, ///< take blocked joints out, then scale q̇_c by one factor s in [0, 1], clip the rest
    RAISE = 1  ///< a command beyond a limit fails with JOINT_LIMIT_EXCEEDED
  };

  /// Position and velocity limits of the joints (jacomp.limits.JointLimits): joints without a
  /// position limit (lower >= upper) or a velocity limit (<= 0) are free on that bound.
  class JointLimits
  {
  public:
    /// The model's URDF limits.
    JointLimits(const pinocchio::Model & model, LimitPolicy policy = LimitPolicy::SCALE);
    /// Explicit limits (n each; +-inf for none). Throws std::invalid_argument on sizes.
    JointLimits(
      const Eigen::VectorXd & lower,
      const Eigen::VectorXd & upper,
      const Eigen::VectorXd & velocity,
      LimitPolicy policy = LimitPolicy::SCALE);
    /// No limits at all (the raw method, never for a command sent to a robot).
    static JointLimits unbounded(Eigen::Index n);

    LimitPolicy policy() const { return policy_; }
    const Eigen::VectorXd & lower() const { return lower_; }
    const Eigen::VectorXd & upper() const { return upper_; }
    const Eigen::VectorXd & velocity() const { return velocity_; }
    Eigen::Index size() const { return lower_.size(); }

    /// REFERENCE_BEYOND_LIMIT (details in ``failure``) if q_t is beyond a position limit.
    Status check_reference(const Eigen::Ref<const Eigen::VectorXd> & q_t, Failure & failure) const;
    /// Joints whose command q_t + Δq + T q̇_c, q̇_t + q̇_c would leave a limit (true = blocked).
    void blocking(
      const Eigen::Ref<const Eigen::VectorXd> & q_t,
      const Eigen::Ref<const Eigen::VectorXd> & v_t,
      const Eigen::Ref<const Eigen::VectorXd> & dq,
      const Eigen::Ref<const Eigen::VectorXd> & v_c,
      double T,
      Eigen::Ref<Eigen::Matrix<bool, Eigen::Dynamic, 1>> blocked) const;
    /// The command for q̇_c (limited in place) added to Δq: writes dq_new, q_d, v_d and the
    /// scale; JOINT_LIMIT_EXCEEDED under RAISE (outputs then undefined, ``failure`` set).
    Status apply(
      const Eigen::Ref<const Eigen::VectorXd> & q_t,
      const Eigen::Ref<const Eigen::VectorXd> & v_t,
      const Eigen::Ref<const Eigen::VectorXd> & dq,
      Eigen::Ref<Eigen::VectorXd> v_c,
      double T,
      Eigen::Ref<Eigen::VectorXd> dq_new,
      Eigen::Ref<Eigen::VectorXd> q_d,
      Eigen::Ref<Eigen::VectorXd> v_d,
      double & scale,
      Failure & failure) const;

  private:
    // a command beyond joint j's bounds (false for NaN, as NumPy's comparisons)
    bool beyond_position(Eigen::Index j, double q) const { return q < lower_[j] || q > upper_[j]; }
    bool beyond_velocity(Eigen::Index j, double v) const { return std::abs(v) > velocity_[j]; }

    LimitPolicy policy_;
    Eigen::VectorXd lower_, upper_, velocity_;
  };
} // namespace jacomp
