// Tasks and constraints (jacomp/task.hpp, frame-task.hpp, com-task.hpp, constraint.hpp).
#include <cmath>
#include <stdexcept>

#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/spatial.hpp>

#include "numeric.hpp"
#include "jacomp/com-task.hpp"
#include "jacomp/constraint.hpp"
#include "jacomp/frame-task.hpp"

namespace jacomp
{
  using internal::all_finite;
  using internal::INF;

  const char * to_string(Status status) noexcept
  {
    switch (status)
    {
    case Status::OK:
      return "ok";
    case Status::SHAPE_MISMATCH:
      return "shape_mismatch";
    case Status::NON_FINITE_INPUT:
      return "non_finite_input";
    case Status::REFERENCE_BEYOND_LIMIT:
      return "reference_beyond_limit";
    case Status::SINGULAR_JACOBIAN:
      return "singular_jacobian";
    case Status::NON_FINITE_RESULT:
      return "non_finite_result";
    case Status::JOINT_LIMIT_EXCEEDED:
      return "joint_limit_exceeded";
    case Status::INVALID_ARGUMENT:
      return "invalid_argument";
    case Status::INPUT_OUT_OF_RANGE:
      return "input_out_of_range";
    case Status::INVALID_QUATERNION:
      return "invalid_quaternion";
    }
    return "unknown";
  }

  std::vector<int> parse_axes(const std::string & axes, bool allow_empty)
  {
    std::vector<int> rows;
    for (char axis : axes)
    {
      const int index = axis == 'x' ? 0 : axis == 'y' ? 1 : axis == 'z' ? 2 : -1;
      bool repeated = false;
      for (int row : rows)
        repeated = repeated || row == index;
      if (index < 0 || repeated)
        throw std::invalid_argument(
          "axes='" + axes + "': expected a non-repeating combination of 'x', 'y', 'z' (e.g. 'xy')");
      rows.push_back(index);
    }
    if (rows.empty() && !allow_empty)
      throw std::invalid_argument("axes: select at least one of 'x', 'y', 'z'");
    return rows;
  }

  namespace
  {
    Eigen::VectorXd broadcast_gain(const Eigen::VectorXd & gain, Eigen::Index size, bool allow_zero, const char * what)
    {
      Eigen::VectorXd out = gain.size() == 1 ? Eigen::VectorXd::Constant(size, gain[0]) : gain;
      if (out.size() != size)
        throw std::invalid_argument(std::string(what) + ": expected 1 or " + std::to_string(size) + " values");
      for (Eigen::Index i = 0; i < size; ++i)
        if (!std::isfinite(out[i]) || out[i] < 0.0 || (!allow_zero && out[i] == 0.0))
          throw std::invalid_argument(std::string(what) + (allow_zero ? " must be non-negative" : " must be positive"));
      return out;
    }
  } // namespace

  Task::Task(
    std::string name,
    std::vector<int> rows,
    Eigen::Index full_dim,
    const Eigen::VectorXd & gain_p,
    const Eigen::VectorXd & gain_d)
  : name_(std::move(name))
  , rows_(std::move(rows))
  , x_d_full_(Eigen::VectorXd::Zero(full_dim))
  , x_d_rows_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows_.size())))
  , xdot_d_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows_.size())))
  , value_(Eigen::VectorXd::Zero(full_dim))
  {
    gain_p_ = broadcast_gain(gain_p, dim(), false, "gain_p (Gamma_P)");
    gain_d_ = broadcast_gain(gain_d, dim(), true, "gain_d (Gamma_D)");
  }

  Status Task::set_target(
    const Eigen::Ref<const Eigen::VectorXd> & x_d, const Eigen::Ref<const Eigen::VectorXd> & xdot_d)
  {
    if (x_d.size() != dim() || xdot_d.size() != dim())
      return Status::SHAPE_MISMATCH;
    if (!all_finite(x_d) || !all_finite(xdot_d))
      return Status::NON_FINITE_INPUT;
    if (!has_target_)
      x_d_full_.setZero();
    for (Eigen::Index r = 0; r < dim(); ++r)
      x_d_full_[rows_[r]] = x_d[r];
    x_d_rows_ = x_d;
    xdot_d_ = xdot_d;
    has_target_ = true;
    holds_measured_ = false;
    return Status::OK;
  }

  void Task::capture_target(const pinocchio::Data & data)
  {
    value(data, x_d_full_);
    for (Eigen::Index r = 0; r < dim(); ++r)
      x_d_rows_[r] = x_d_full_[rows_[r]];
    xdot_d_.setZero();
    has_target_ = true;
  }

  void Task::release_target()
  {
    if (holds_measured_)
      has_target_ = false;
  }

  void Task::error(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const
  {
    // value_ is a workspace: error is logically const
    Eigen::VectorXd & value = const_cast<Eigen::VectorXd &>(value_);
    this->value(data, value);
    for (Eigen::Index r = 0; r < dim(); ++r)
      out[r] = x_d_rows_[r] - value[rows_[r]];
  }

  namespace
  {
    std::vector<int> frame_rows(const std::vector<int> & linear, const std::vector<int> & angular)
    {
      std::vector<int> rows(linear);
      for (int axis : angular)
        rows.push_back(3 + axis);
      return rows;
    }

    int checked_frame(const pinocchio::Model & model, const std::string & frame)
    {
      if (!model.existFrame(frame))
        throw std::invalid_argument("unknown frame '" + frame + "'");
      return static_cast<int>(model.getFrameId(frame));
    }

    std::vector<int> selection(const std::string & axes, const std::string & angular_axes)
    {
      auto rows = frame_rows(parse_axes(axes, true), parse_axes(angular_axes, true));
      if (rows.empty())
        throw std::invalid_argument("select at least one of axes or angular_axes");
      return rows;
    }
  } // namespace

  FrameTask::FrameTask(
    const pinocchio::Model & model,
    const std::string & frame,
    const std::string & axes,
    const std::string & angular_axes,
    const Eigen::VectorXd & gain_p,
    const Eigen::VectorXd & gain_d)
  : Task(frame, selection(axes, angular_axes), 6, gain_p, gain_d)
  , frame_id_(checked_frame(model, frame))
  , linear_(parse_axes(axes, true))
  , angular_(parse_axes(angular_axes, true))
  , frame_jacobian_(pinocchio::Data::Matrix6x::Zero(6, model.nv))
  {
  }

  Status FrameTask::set_target(
    const Eigen::Ref<const Eigen::VectorXd> & x_d, const Eigen::Ref<const Eigen::VectorXd> & xdot_d)
  {
    if (has_orientation())
      return Status::INVALID_ARGUMENT; // a task with angular rows takes a placement
    return Task::set_target(x_d, xdot_d);
  }

  Status FrameTask::set_target(const pinocchio::SE3 & placement, const Eigen::Ref<const Eigen::VectorXd> & xdot_d)
  {
    if (xdot_d.size() != dim())
      return Status::SHAPE_MISMATCH;
    if (!all_finite(xdot_d) || !placement.toHomogeneousMatrix().allFinite())
      return Status::NON_FINITE_INPUT;
    x_d_full_.head<3>() = placement.translation();
    x_d_full_.tail<3>() = pinocchio::log3(placement.rotation());
    for (Eigen::Index r = 0; r < dim(); ++r)
      x_d_rows_[r] = x_d_full_[rows_[r]];
    xdot_d_ = xdot_d;
    R_d_ = placement.rotation();
    has_target_ = true;
    holds_measured_ = false;
    return Status::OK;
  }

  void FrameTask::capture_target(const pinocchio::Data & data)
  {
    Task::capture_target(data);
    R_d_ = data.oMf[frame_id_].rotation();
  }

  void FrameTask::value(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const
  {
    const pinocchio::SE3 & placement = data.oMf[frame_id_];
    out.head<3>() = placement.translation();
    out.tail<3>() = pinocchio::log3(placement.rotation());
  }

  void FrameTask::jacobian(const pinocchio::Model & model, pinocchio::Data & data, Eigen::Ref<Eigen::MatrixXd> out)
  {
    frame_jacobian_.setZero();
    pinocchio::getFrameJacobian(
      model, data, static_cast<pinocchio::FrameIndex>(frame_id_), pinocchio::LOCAL_WORLD_ALIGNED, frame_jacobian_);
    for (Eigen::Index r = 0; r < dim(); ++r)
      out.row(r) = frame_jacobian_.row(rows_[r]);
  }

  void FrameTask::error(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const
  {
    const pinocchio::SE3 & placement = data.oMf[frame_id_];
    Eigen::Index r = 0;
    for (int axis : linear_)
      out[r++] = x_d_full_[axis] - placement.translation()[axis];
    if (angular_.empty())
      return;
    const Eigen::Matrix3d R_err = R_d_ * placement.rotation().transpose();
    const Eigen::Vector3d angular = pinocchio::log3(R_err);
    for (int axis : angular_)
      out[r++] = angular[axis];
  }

  ComTask::ComTask(const std::string & axes, const Eigen::VectorXd & gain_p, const Eigen::VectorXd & gain_d)
  : Task("com", parse_axes(axes), 3, gain_p, gain_d)
  {
  }

  void ComTask::value(const pinocchio::Data & data, Eigen::Ref<Eigen::VectorXd> out) const
  {
    out = data.com[0];
  }

  void ComTask::jacobian(const pinocchio::Model &, pinocchio::Data & data, Eigen::Ref<Eigen::MatrixXd> out)
  {
    for (Eigen::Index r = 0; r < dim(); ++r)
      out.row(r) = data.Jcom.row(rows_[r]);
  }

  Constraint::Constraint(std::shared_ptr<Task> task)
  : task_(std::move(task))
  {
    if (!task_)
      throw std::invalid_argument("a constraint needs a task");
    c_ = Eigen::VectorXd::Zero(task_->dim());
  }

  Status Constraint::set_velocity(const Eigen::Ref<const Eigen::VectorXd> & c)
  {
    if (c.size() != dim())
      return Status::SHAPE_MISMATCH;
    if (!all_finite(c))
      return Status::NON_FINITE_INPUT;
    c_ = c;
    return Status::OK;
  }
} // namespace jacomp
