// The compensator step (jacomp/compensator.hpp).
#include <cmath>
#include <stdexcept>

#include "numeric.hpp"
#include "jacomp/compensator.hpp"

namespace jacomp
{
  using internal::all_finite;
  using internal::all_within;
  using internal::INF;

  Compensator::Compensator(
    const pinocchio::Model & model,
    std::vector<std::shared_ptr<Task>> tasks,
    std::vector<std::shared_ptr<Constraint>> constraints,
    const Inverse & inverse,
    const JointLimits & limits,
    std::optional<LyapunovLimiter> limiter,
    CompensatorOptions options)
  : stack_(model, std::move(tasks), std::move(constraints), options.support)
  , inverse_(inverse.clone())
  , limits_(limits)
  , limiter_(std::move(limiter))
  , T_(options.T)
  , posture_gain_(options.posture_gain)
  , max_magnitude_(options.max_magnitude)
  , quaternion_tolerance_(options.quaternion_tolerance)
  {
    if (!(T_ > 0.0) || !std::isfinite(T_))
      throw std::invalid_argument("T (sample period, s) must be a finite positive number");
    if (!(posture_gain_ >= 0.0) || !std::isfinite(posture_gain_))
      throw std::invalid_argument("posture_gain (1/s) must be a finite number >= 0");
    if (!(max_magnitude_ > 0.0) || !std::isfinite(max_magnitude_))
      throw std::invalid_argument("max_magnitude must be a finite positive number");
    if (!(quaternion_tolerance_ >= 0.0) || !std::isfinite(quaternion_tolerance_))
      throw std::invalid_argument("quaternion_tolerance must be a finite number >= 0");
    const Eigen::Index n = stack_.joints().n, m = stack_.m();
    if (limits_.size() != n)
      throw std::invalid_argument("joint limits of " + std::to_string(limits_.size()) + " joints, expected " + std::to_string(n));
    if (limiter_ && limiter_->size() != n)
      throw std::invalid_argument("limiter gains of " + std::to_string(limiter_->size()) + " joints, expected " + std::to_string(n));
    inverse_->resize(m, n);
    dq_ = Eigen::VectorXd::Zero(n);
    correction_.q_d = correction_.v_d = correction_.dq = correction_.v_c = Eigen::VectorXd::Zero(n);
    correction_.x_err = Eigen::VectorXd::Zero(stack_.m_t());
    J_blocked_ = Eigen::MatrixXd::Zero(m, n);
    blocked_ = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(n, false);
    v_c_ = posture_ = q_e_ = v_a_ = dq_new_ = q_d_ = v_d_ = Eigen::VectorXd::Zero(n);
    rhs_ = Eigen::VectorXd::Zero(m);
  }

  Status Compensator::check(
    const Eigen::Ref<const Eigen::VectorXd> & q_t,
    const Eigen::Ref<const Eigen::VectorXd> & v_t,
    const Eigen::Ref<const Eigen::VectorXd> & q_a,
    const Eigen::Ref<const Eigen::VectorXd> & v_a)
  {
    const pinocchio::Model & model = stack_.model();
    const Eigen::Index n = stack_.joints().n;
    failure_ = Failure{};
    if (q_t.size() != n || v_t.size() != n || q_a.size() != model.nq || v_a.size() != model.nv)
      failure_.status = Status::SHAPE_MISMATCH;
    else if (
      !all_within(q_t, max_magnitude_) || !all_within(v_t, max_magnitude_) || !all_within(q_a, max_magnitude_)
      || !all_within(v_a, max_magnitude_))
    {
      // one bound test for all (it fails on NaN too); then which failure, as the Python path reports it
      if (!all_finite(q_t) || !all_finite(v_t) || !all_finite(q_a) || !all_finite(v_a))
        failure_.status = Status::NON_FINITE_INPUT;
      else if (limits_.check_reference(q_t, failure_) == Status::OK)
        failure_.status = Status::INPUT_OUT_OF_RANGE;
    }
    else if (stack_.joints().floating_base && std::abs(q_a.segment<4>(3).norm() - 1.0) > quaternion_tolerance_)
      failure_.status = Status::INVALID_QUATERNION; // a zero or unnormalised quaternion: another rotation
    else
      limits_.check_reference(q_t, failure_);
    return failure_.status;
  }

  Status Compensator::step(
    const Eigen::Ref<const Eigen::VectorXd> & q_t,
    const Eigen::Ref<const Eigen::VectorXd> & v_t,
    const Eigen::Ref<const Eigen::VectorXd> & q_a,
    const Eigen::Ref<const Eigen::VectorXd> & v_a)
  {
    if (check(q_t, v_t, q_a, v_a) != Status::OK)
      return failure_.status;
    const bool capturing = !stack_.targets_ready();
    stack_.update(q_a, v_a);
    // q̇_c from the inverse (eq. 2/16), with the posture task in the null space
    solution_ = solve(stack_.J(), false);
    if (solution_.status == Status::OK && limits_.policy() == LimitPolicy::SCALE)
    {
      // joints at a stop leave the solution, the others make up for them
      limits_.blocking(q_t, v_t, dq_, v_c_, T_, blocked_);
      if (blocked_.any() && !blocked_.all())
      {
        J_blocked_ = stack_.J();
        for (Eigen::Index j = 0; j < blocked_.size(); ++j)
          if (blocked_[j])
            J_blocked_.col(j).setZero();
        solution_ = solve(J_blocked_, true);
      }
    }
    Status status = solution_.status;
    if (status == Status::SINGULAR_JACOBIAN)
    {
      failure_.status = status;
      failure_.condition = solution_.condition;
      failure_.limit = solution_.limit;
    }
    double scale = 1.0;
    if (status == Status::OK && limiter_) // Sec. IV-B: alter the posture slowly enough for eq. (14)
    {
      const auto & joints = stack_.joints();
      for (Eigen::Index j = 0; j < joints.n; ++j)
      {
        q_e_[j] = q_t[j] + dq_[j] - q_a[joints.idx_q[j]];
        v_a_[j] = v_a[joints.idx_v[j]];
      }
      scale = limiter_->scale(v_c_, q_e_, v_a_, v_t);
      v_c_ *= scale;
    }
    if (status == Status::OK && !all_finite(v_c_))
      status = failure_.status = Status::NON_FINITE_RESULT;
    double limited = 1.0;
    if (status == Status::OK)
      status = limits_.apply(q_t, v_t, dq_, v_c_, T_, dq_new_, q_d_, v_d_, limited, failure_);
    if (status != Status::OK)
    {
      if (capturing) // nothing may stay changed: targets captured by this call are released
        stack_.release_targets();
      return status;
    }
    dq_ = dq_new_;
    correction_.q_d = q_d_;
    correction_.v_d = v_d_;
    correction_.dq = dq_;
    correction_.v_c = v_c_;
    correction_.x_err = stack_.x_err();
    correction_.condition = solution_.condition;
    correction_.v_c_norm = std::sqrt(v_c_.dot(v_c_));
    correction_.scale = scale * limited;
    return Status::OK;
  }

  InverseSolution Compensator::solve(const Eigen::MatrixXd & J, bool frozen)
  {
    if (posture_gain_ == 0.0)
      return inverse_->solve(J, stack_.rhs(), v_c_);
    // the posture task in the null space: u + J^#(rhs - J u), u = -posture_gain Δq
    posture_ = dq_ * -posture_gain_;
    if (frozen)
      for (Eigen::Index j = 0; j < blocked_.size(); ++j)
        if (blocked_[j])
          posture_[j] = 0.0;
    rhs_ = stack_.rhs();
    rhs_.noalias() -= J * posture_;
    const InverseSolution solution = inverse_->solve(J, rhs_, v_c_);
    v_c_ += posture_;
    return solution;
  }

  void Compensator::reset()
  {
    stack_.release_targets();
    dq_.setZero();
  }

  Status Compensator::reset(const Eigen::Ref<const Eigen::VectorXd> & dq)
  {
    if (dq.size() != dq_.size())
      return Status::SHAPE_MISMATCH;
    if (!all_finite(dq))
      return Status::NON_FINITE_INPUT;
    stack_.release_targets();
    dq_ = dq;
    return Status::OK;
  }
} // namespace jacomp
