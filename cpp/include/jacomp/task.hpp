// The task base class: a task coordinate x_c in selected axes with its target and gains (Sec. II).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody.hpp>

#include "jacomp/status.hpp"

namespace jacomp
{
  /// Γ_P in 1/s (jacomp.tasks.task.DEFAULT_GAIN_P).
  constexpr double DEFAULT_GAIN_P = 5.0;
  /// Γ_D, dimensionless (jacomp.tasks.task.DEFAULT_GAIN_D).
  constexpr double DEFAULT_GAIN_D = 0.1;

  /// Indices 0..2 of a Cartesian axes selection such as "xy" (order kept); throws
  /// std::invalid_argument on anything but a non-repeating combination of x, y, z.
  std::vector<int> parse_axes(const std::string & axes, bool allow_empty = false);

  /// A task coordinate x_c(q) in selected rows of its full coordinates, eq. (1).
  ///
  /// Its two duties are the error Δx_c = x_d - x_a and the Jacobian J (dim, nv), both read from
  /// a Pinocchio Data on which the stack has run the kinematics. Without a target the task holds
  /// the value measured at the compensator's first step (`capture_target`). Everything after
  /// construction is allocation-free and does not throw.
  class Task
  {
  public:
    virtual ~Task() = default;

    /// Number of rows m of this task.
    Eigen::Index dim() const { return static_cast<Eigen::Index>(rows_.size()); }
    /// Selected rows of the full coordinates (position 0..2, then rotation 3..5 for a frame).
    const std::vector<int> & rows() const { return rows_; }
    const std::string & name() const { return name_; }
    const Eigen::VectorXd & gain_p() const { return gain_p_; }
    const Eigen::VectorXd & gain_d() const { return gain_d_; }

    /// True when the kinematics must compute the centre of mass and its Jacobian.
    virtual bool needs_com() const { return false; }
    /// The frame whose placement the task reads, or -1.
    virtual int frame_id() const { return -1; }

    bool has_target() const { return has_target_; }
    /// True while the task holds a captured value (no user target): `release_target` forgets it.
    bool holds_measured() const { return holds_measured_; }
    /// x_d in the selected rows (dim).
    const Eigen::VectorXd & target() const { return x_d_rows_; }
    /// ẋ_d in the selected rows (dim), zero by default.
    const Eigen::VectorXd & target_velocity() const { return xdot_d_; }

    /// Set x_d and ẋ_d (dim each) in the selected rows, world frame. INVALID_ARGUMENT for a
    /// frame task with rotation rows (its target is a placement), SHAPE_MISMATCH on sizes,
    /// NON_FINITE_INPUT on NaN or Inf; the task is unchanged then.
    virtual Status set_target(
      const Eigen::Ref<const Eigen::VectorXd> & x_d, const Eigen::Ref<const Eigen::VectorXd> & xdot_d);
    /// Hold the current value: x_d := x_a, ẋ_d := 0 (after the kinematics).
    virtual void capture_target(const pinocchio::Data & data);
    /// Forget a captured target, so that the next first step captures it again.
    void release_target();

    /// All coordinates of the task point (full_dim), world frame.
    virtual void value(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const = 0;
    /// J (dim, nv) of the selected rows, world-aligned, in Pinocchio's v.
    virtual void jacobian(
      const pinocchio::Model & model, pinocchio::Data & data, Eigen::Ref<Eigen::MatrixXd> out) = 0;
    /// Δx_c = x_d - x_a (dim) in the selected rows.
    virtual void error(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const;

  protected:
    /// ``gain_p`` > 0 and ``gain_d`` >= 0 are scalars broadcast to the rows, or one per row.
    Task(
      std::string name,
      std::vector<int> rows,
      Eigen::Index full_dim,
      const Eigen::VectorXd & gain_p,
      const Eigen::VectorXd & gain_d);

    std::string name_;
    std::vector<int> rows_;
    Eigen::VectorXd gain_p_, gain_d_;
    Eigen::VectorXd x_d_full_; ///< full_dim coordinates
    Eigen::VectorXd x_d_rows_; ///< x_d in the selected rows
    Eigen::VectorXd xdot_d_;
    Eigen::VectorXd value_; ///< workspace (full_dim)
    bool has_target_ = false;
    bool holds_measured_ = true;
  };
} // namespace jacomp
