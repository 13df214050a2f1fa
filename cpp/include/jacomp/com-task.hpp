// Centre-of-mass task: the CoM of the whole robot in selected axes.
#pragma once

#include "jacomp/task.hpp"

namespace jacomp
{
  /// Position of the centre of mass in ``axes``, world frame, metres (jacomp.tasks.ComTask).
  class ComTask : public Task
  {
  public:
    /// Throws std::invalid_argument for an invalid axes selection.
    explicit ComTask(
      const std::string & axes = "xy",
      const Eigen::VectorXd & gain_p = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_P),
      const Eigen::VectorXd & gain_d = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_D));

    bool needs_com() const override { return true; }
    void value(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const override;
    void jacobian(
      const pinocchio::Model & model, pinocchio::Data & data, Eigen::Ref<Eigen::MatrixXd> out) override;
  };
} // namespace jacomp
