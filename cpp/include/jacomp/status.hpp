// The outcome of a real-time call: a status value instead of an exception.
#pragma once

namespace jacomp
{
  /// What a step (or a call made inside a control loop) did; OK or the reason nothing changed.
  /// The Python layer turns each value into the matching `jacomp.JacompError` subclass.
  enum class Status : int
  {
    OK = 0,
    SHAPE_MISMATCH = 1,         ///< an input of the wrong size (ShapeMismatch)
    NON_FINITE_INPUT = 2,       ///< NaN or Inf in an input (NonFiniteValue)
    REFERENCE_BEYOND_LIMIT = 3, ///< q_t itself beyond a position limit (JointLimitExceeded)
    SINGULAR_JACOBIAN = 4,      ///< J J^T (+ k I) singular or too badly conditioned (SingularJacobian)
    NON_FINITE_RESULT = 5,      ///< the correction overflowed to NaN or Inf (NonFiniteValue)
    JOINT_LIMIT_EXCEEDED = 6,   ///< a command beyond a limit under the "raise" policy (JointLimitExceeded)
    INVALID_ARGUMENT = 7,       ///< a target or frame the task or stack cannot take (JacompError)
    INPUT_OUT_OF_RANGE = 8,     ///< an input entry beyond ±max_magnitude: no robot's state (InvalidParameter)
    INVALID_QUATERNION = 9      ///< a measured base quaternion whose norm is not 1 (InvalidParameter)
  };

  /// Which bound a JOINT_LIMIT_EXCEEDED or REFERENCE_BEYOND_LIMIT broke.
  enum class LimitKind : int
  {
    POSITION = 0,
    VELOCITY = 1,
    REFERENCE_POSITION = 2
  };

  /// The details of the last failure, for an error message (valid until the next call).
  struct Failure
  {
    Status status = Status::OK;
    int joint = -1; ///< joint index in the joint space (limits only)
    LimitKind kind = LimitKind::POSITION;
    double value = 0.0;     ///< the offending command or reference (limits only)
    double limit = 0.0;     ///< the bound it broke (limits), or the condition bound (SINGULAR_JACOBIAN)
    double condition = 0.0; ///< the estimated cond(J J^T + k I) (SINGULAR_JACOBIAN)
  };

  /// A short name of a status, e.g. "singular_jacobian".
  const char * to_string(Status status) noexcept;
} // namespace jacomp
