// Frame task: the position (and optionally the orientation) of a frame in selected axes.
#pragma once

#include <pinocchio/spatial.hpp>

#include "jacomp/task.hpp"

namespace jacomp
{
  /// Position of a frame in ``axes`` and rotation about ``angular_axes``, world frame
  /// (jacomp.tasks.FrameTask). Rows: the selected position axes, then the selected angular
  /// axes. The position error is x_d - x_a (m); the orientation error log3(R_d R_a^T) (rad,
  /// world frame), matching the angular rows of the LOCAL_WORLD_ALIGNED frame Jacobian.
  class FrameTask : public Task
  {
  public:
    /// Throws std::invalid_argument for an unknown frame or an empty selection.
    FrameTask(
      const pinocchio::Model & model,
      const std::string & frame,
      const std::string & axes = "xyz",
      const std::string & angular_axes = "",
      const Eigen::VectorXd & gain_p = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_P),
      const Eigen::VectorXd & gain_d = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_D));

    int frame_id() const override { return frame_id_; }
    bool has_orientation() const { return !angular_.empty(); }
    /// R_d, the target rotation (identity until set or captured).
    const Eigen::Matrix3d & target_rotation() const { return R_d_; }

    Status set_target(
      const Eigen::Ref<const Eigen::VectorXd> & x_d,
      const Eigen::Ref<const Eigen::VectorXd> & xdot_d) override;
    /// A full target placement: its translation and log3(rotation) in the selected rows, and R_d.
    Status set_target(const pinocchio::SE3 & placement, const Eigen::Ref<const Eigen::VectorXd> & xdot_d);
    void capture_target(const pinocchio::Data & data) override;

    void value(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const override;
    void jacobian(
      const pinocchio::Model & model, pinocchio::Data & data, Eigen::Ref<Eigen::MatrixXd> out) override;
    void error(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const override;

  private:
    int frame_id_;
    std::vector<int> linear_, angular_;
    Eigen::Matrix3d R_d_ = Eigen::Matrix3d::Identity();
    pinocchio::Data::Matrix6x frame_jacobian_; ///< (6, nv) workspace
  };
} // namespace jacomp
