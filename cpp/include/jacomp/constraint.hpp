// Constraints J_c q̇ = c: a task coordinate whose velocity is prescribed (Sec. II).
#pragma once

#include <memory>

#include "jacomp/task.hpp"

namespace jacomp
{
  /// J_c q̇_c = c on the coordinate of ``task`` (its target and gains are not used); c = 0 holds
  /// the point where it is, a non-zero c moves it with that velocity (m/s, rad/s, world frame).
  class Constraint
  {
  public:
    explicit Constraint(std::shared_ptr<Task> task);

    const std::shared_ptr<Task> & task() const { return task_; }
    Eigen::Index dim() const { return task_->dim(); }
    const Eigen::VectorXd & velocity() const { return c_; }
    /// Prescribe c (dim); SHAPE_MISMATCH or NON_FINITE_INPUT leave it unchanged.
    Status set_velocity(const Eigen::Ref<const Eigen::VectorXd> & c);

  private:
    std::shared_ptr<Task> task_;
    Eigen::VectorXd c_;
  };
} // namespace jacomp
