// Joint limits of the online path and the Lyapunov limiter (jacomp/limits.hpp, limiter.hpp).
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "numeric.hpp"
#include "jacomp/limiter.hpp"
#include "jacomp/limits.hpp"

namespace jacomp
{
  using internal::all_finite;
  using internal::INF;

  namespace
  {
    double sign(double x) { return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : x; } // np.sign (NaN stays NaN)
  } // namespace

  JointLimits::JointLimits(const pinocchio::Model & model, LimitPolicy policy)
  : policy_(policy)
  {
    const JointSpace joints(model);
    lower_.resize(joints.n);
    upper_.resize(joints.n);
    velocity_.resize(joints.n);
    for (Eigen::Index j = 0; j < joints.n; ++j)
    {
      lower_[j] = model.lowerPositionLimit[joints.idx_q[j]];
      upper_[j] = model.upperPositionLimit[joints.idx_q[j]];
      if (!(lower_[j] < upper_[j]))
        lower_[j] = -INF, upper_[j] = INF;
      velocity_[j] = model.velocityLimit[joints.idx_v[j]];
      if (!(velocity_[j] > 0.0))
        velocity_[j] = INF;
    }
  }

  JointLimits::JointLimits(
    const Eigen::VectorXd & lower, const Eigen::VectorXd & upper, const Eigen::VectorXd & velocity, LimitPolicy policy)
  : policy_(policy)
  , lower_(lower)
  , upper_(upper)
  , velocity_(velocity)
  {
    if (upper.size() != lower.size() || velocity.size() != lower.size())
      throw std::invalid_argument("joint limits: lower, upper and velocity need one value per joint");
  }

  JointLimits JointLimits::unbounded(Eigen::Index n)
  {
    return JointLimits(
      Eigen::VectorXd::Constant(n, -INF), Eigen::VectorXd::Constant(n, INF), Eigen::VectorXd::Constant(n, INF));
  }

  Status JointLimits::check_reference(const Eigen::Ref<const Eigen::VectorXd> & q_t, Failure & failure) const
  {
    for (Eigen::Index j = 0; j < size(); ++j)
    {
      if (q_t[j] < lower_[j] - REFERENCE_TOLERANCE || q_t[j] > upper_[j] + REFERENCE_TOLERANCE)
      {
        failure = Failure{};
        failure.status = Status::REFERENCE_BEYOND_LIMIT;
        failure.joint = static_cast<int>(j);
        failure.kind = LimitKind::REFERENCE_POSITION;
        failure.value = q_t[j];
        failure.limit = q_t[j] < lower_[j] ? lower_[j] : upper_[j];
        return failure.status;
      }
    }
    return Status::OK;
  }

  void JointLimits::blocking(
    const Eigen::Ref<const Eigen::VectorXd> & q_t,
    const Eigen::Ref<const Eigen::VectorXd> & v_t,
    const Eigen::Ref<const Eigen::VectorXd> & dq,
    const Eigen::Ref<const Eigen::VectorXd> & v_c,
    double T,
    Eigen::Ref<Eigen::Matrix<bool, Eigen::Dynamic, 1>> blocked) const
  {
    for (Eigen::Index j = 0; j < size(); ++j)
    {
      blocked[j] = beyond_position(j, q_t[j] + dq[j] + T * v_c[j]) || beyond_velocity(j, v_t[j] + v_c[j]);
    }
  }

  Status JointLimits::apply(
    const Eigen::Ref<const Eigen::VectorXd> & q_t,
    const Eigen::Ref<const Eigen::VectorXd> & v_t,
    const Eigen::Ref<const Eigen::VectorXd> & dq,
    Eigen::Ref<Eigen::VectorXd> v_c,
    double T,
    Eigen::Ref<Eigen::VectorXd> dq_new,
    Eigen::Ref<Eigen::VectorXd> q_d,
    Eigen::Ref<Eigen::VectorXd> v_d,
    double & scale,
    Failure & failure) const
  {
    bool inside = true;
    for (Eigen::Index j = 0; j < size(); ++j)
    {
      dq_new[j] = v_c[j] * T + dq[j];
      q_d[j] = q_t[j] + dq_new[j];
      v_d[j] = v_t[j] + v_c[j];
      inside = inside && q_d[j] >= lower_[j] && q_d[j] <= upper_[j] && std::abs(v_d[j]) <= velocity_[j];
    }
    scale = 1.0;
    if (inside)
      return Status::OK;
    if (policy_ == LimitPolicy::RAISE)
    {
      for (Eigen::Index j = 0; j < size(); ++j)
      {
        failure = Failure{};
        failure.status = Status::JOINT_LIMIT_EXCEEDED;
        failure.joint = static_cast<int>(j);
        if (beyond_position(j, q_d[j]))
        {
          failure.kind = LimitKind::POSITION;
          failure.value = q_d[j];
          failure.limit = q_d[j] < lower_[j] ? lower_[j] : upper_[j];
          return failure.status;
        }
        if (beyond_velocity(j, v_d[j]))
        {
          failure.kind = LimitKind::VELOCITY;
          failure.value = v_d[j];
          failure.limit = velocity_[j];
          return failure.status;
        }
      }
      failure = Failure{};
    }
    // the largest s in [0, 1] that keeps q_t + Δq + T s q̇_c and q̇_t + s q̇_c within the limits
    for (Eigen::Index j = 0; j < size(); ++j)
    {
      const double step = v_c[j] * T, base = q_t[j] + dq[j];
      const double to_upper = upper_[j] - base, to_lower = lower_[j] - base;
      if (step > 0.0 && to_upper * sign(step) >= 0.0)
        scale = std::min(scale, to_upper / step);
      if (step < 0.0 && to_lower * sign(step) >= 0.0)
        scale = std::min(scale, to_lower / step);
      const double v_up = velocity_[j] - v_t[j], v_down = -velocity_[j] - v_t[j];
      if (v_c[j] > 0.0 && v_up * sign(v_c[j]) >= 0.0)
        scale = std::min(scale, v_up / v_c[j]);
      if (v_c[j] < 0.0 && v_down * sign(v_c[j]) >= 0.0)
        scale = std::min(scale, v_down / v_c[j]);
    }
    scale = std::max(0.0, scale);
    for (Eigen::Index j = 0; j < size(); ++j) // clip only what s = 0 cannot fix
    {
      v_c[j] = v_c[j] * scale;
      const double base = q_t[j] + dq[j];
      q_d[j] = std::min(std::max(base + T * v_c[j], lower_[j]), upper_[j]);
      v_d[j] = std::min(std::max(v_t[j] + v_c[j], -velocity_[j]), velocity_[j]);
      dq_new[j] = q_d[j] - q_t[j];
    }
    return Status::OK;
  }

  LyapunovLimiter::LyapunovLimiter(const Eigen::VectorXd & K_P, const Eigen::VectorXd & K_D, BoundForm form)
  : K_P_(K_P)
  , K_D_(K_D)
  , form_(form)
  {
    if (K_P.size() != K_D.size() || K_P.size() == 0)
      throw std::invalid_argument("limiter: K_P and K_D need one value per joint");
    for (Eigen::Index j = 0; j < K_P.size(); ++j)
      if (!(K_P[j] > 0.0 && K_D[j] > 0.0) || !std::isfinite(K_P[j]) || !std::isfinite(K_D[j]))
        throw std::invalid_argument("limiter: K_P and K_D must be finite and positive");
  }

  double LyapunovLimiter::scale(
    const Eigen::Ref<const Eigen::VectorXd> & v_c,
    const Eigen::Ref<const Eigen::VectorXd> & q_e,
    const Eigen::Ref<const Eigen::VectorXd> & v_a,
    const Eigen::Ref<const Eigen::VectorXd> & v_t) const
  {
    bool capped = false, undefined = false; // np.min propagates NaN
    double smallest = INF;
    for (Eigen::Index j = 0; j < size(); ++j)
    {
      const double damping = K_D_[j] * (v_a[j] * v_a[j]);
      double s, bound;
      if (form_ == BoundForm::DERIVED)
      {
        s = sign(q_e[j]);
        bound = damping / (K_P_[j] * q_e[j]) - v_t[j] + 2 * v_a[j];
      }
      else
      {
        const double divisor = K_P_[j] * q_e[j] + K_D_[j] * v_a[j];
        s = sign(divisor);
        bound = damping / divisor - v_t[j];
      }
      if (!(s * v_c[j] > 0.0)) // the bound caps α on this joint only
        continue;
      capped = true;
      const double room = s * bound; // <= 0: no α > 0 satisfies the bound
      const double ratio = room > 0.0 ? bound / v_c[j] : 0.0;
      undefined = undefined || std::isnan(ratio);
      smallest = std::min(smallest, ratio);
    }
    if (!capped)
      return 1.0;
    return undefined ? std::numeric_limits<double>::quiet_NaN() : std::min(std::max(smallest, 0.0), 1.0);
  }
} // namespace jacomp
