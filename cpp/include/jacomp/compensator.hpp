// The Jacobi Compensation loop (Figs. 1 and 5): q_d = q_t + Δq, with Δq = ∫ J^#(q_a) ẋ dt.
#pragma once

#include <memory>
#include <optional>

#include "jacomp/inverses.hpp"
#include "jacomp/limiter.hpp"
#include "jacomp/limits.hpp"
#include "jacomp/stack.hpp"

namespace jacomp
{
  /// Sample period T of the loop in seconds: the paper's 4 ms (jacomp.DEFAULT_T).
  constexpr double DEFAULT_T = 0.004;
  /// Largest |value| of an input, rad, m, rad/s, m/s: no robot's state (jacomp._validation.MAX_MAGNITUDE).
  constexpr double MAX_MAGNITUDE = 1e6;
  /// How far from 1 the norm of a measured base quaternion may be (jacomp.compensator.QUATERNION_TOLERANCE).
  constexpr double QUATERNION_TOLERANCE = 1e-3;

  /// One sample's command and diagnostics (jacomp.Correction); views valid until the next step.
  struct Correction
  {
    Eigen::VectorXd q_d;    ///< q_t + Δq (n), rad
    Eigen::VectorXd v_d;    ///< q̇_t + q̇_c (n), rad/s
    Eigen::VectorXd dq;     ///< Δq (n), rad
    Eigen::VectorXd v_c; ///< J^#(q_a) [ẋ_c; c] (n), eq. (2), rad/s
    Eigen::VectorXd x_err;  ///< Δx_c (m_t)
    double condition = 0.0; ///< estimated cond(J J^T + k I)
    double v_c_norm = 0.0;
    double scale = 1.0; ///< factor of the Lyapunov limiter and the joint limits
  };

  struct CompensatorOptions
  {
    double T = DEFAULT_T;       ///< sample period, s
    double posture_gain = 0.0;  ///< 1/s: pulls Δq to 0 in the null space of the stack
    int support = -1;           ///< support frame of a floating base
    double max_magnitude = MAX_MAGNITUDE;               ///< larger |input|: INPUT_OUT_OF_RANGE
    double quaternion_tolerance = QUATERNION_TOLERANCE; ///< | |q_a[3:7]| - 1 | above: INVALID_QUATERNION
  };

  /// Jacobi Compensation of a precalculated joint trajectory (jacomp.Compensator).
  ///
  /// Everything is allocated at construction; `step` neither allocates nor throws, and on any
  /// failure it changes nothing (Δq kept, targets captured by the failed call released).
  class Compensator
  {
  public:
    /// Throws std::invalid_argument on inconsistent arguments. The model must outlive it.
    Compensator(
      const pinocchio::Model & model,
      std::vector<std::shared_ptr<Task>> tasks,
      std::vector<std::shared_ptr<Constraint>> constraints,
      const Inverse & inverse,
      const JointLimits & limits,
      std::optional<LyapunovLimiter> limiter = std::nullopt,
      CompensatorOptions options = {});

    /// One sample: q_t, v_t (n), q_a (nq), v_a (nv) in Pinocchio's layout.
    Status step(
      const Eigen::Ref<const Eigen::VectorXd> & q_t,
      const Eigen::Ref<const Eigen::VectorXd> & v_t,
      const Eigen::Ref<const Eigen::VectorXd> & q_a,
      const Eigen::Ref<const Eigen::VectorXd> & v_a);
    /// Check the inputs as `step` does, without changing anything: SHAPE_MISMATCH,
    /// NON_FINITE_INPUT, REFERENCE_BEYOND_LIMIT, INPUT_OUT_OF_RANGE (in that order of precedence,
    /// as the Python path reports them), then INVALID_QUATERNION, then REFERENCE_BEYOND_LIMIT.
    Status check(
      const Eigen::Ref<const Eigen::VectorXd> & q_t,
      const Eigen::Ref<const Eigen::VectorXd> & v_t,
      const Eigen::Ref<const Eigen::VectorXd> & q_a,
      const Eigen::Ref<const Eigen::VectorXd> & v_a);

    /// The last successful step's command.
    const Correction & correction() const { return correction_; }
    /// Why the last failed call failed.
    const Failure & failure() const { return failure_; }

    /// Δq := 0; tasks without a user target capture it again.
    void reset();
    /// Δq := dq (n); SHAPE_MISMATCH or NON_FINITE_INPUT change nothing.
    Status reset(const Eigen::Ref<const Eigen::VectorXd> & dq);
    Status set_support(int frame_id) { return stack_.set_support(frame_id); }

    const Eigen::VectorXd & dq() const { return dq_; }
    TaskStack & stack() { return stack_; }
    const TaskStack & stack() const { return stack_; }
    const JointLimits & limits() const { return limits_; }
    double T() const { return T_; }

  private:
    Status correction_step();
    InverseSolution solve(const Eigen::MatrixXd & J, bool frozen);

    TaskStack stack_;
    std::unique_ptr<Inverse> inverse_;
    JointLimits limits_;
    std::optional<LyapunovLimiter> limiter_;
    double T_, posture_gain_, max_magnitude_, quaternion_tolerance_;
    Eigen::VectorXd dq_;
    Correction correction_;
    Failure failure_;
    // workspaces
    Eigen::MatrixXd J_blocked_;
    Eigen::Matrix<bool, Eigen::Dynamic, 1> blocked_;
    Eigen::VectorXd v_c_, posture_, rhs_, q_e_, v_a_, dq_new_, q_d_, v_d_;
    InverseSolution solution_;
  };
} // namespace jacomp
