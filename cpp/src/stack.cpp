// The stack with the support eliminated (jacomp/stack.hpp).
#include <algorithm>
#include <stdexcept>

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>

#include "jacomp/stack.hpp"

namespace jacomp
{
  namespace
  {
    constexpr Eigen::Index FLOATING_BASE_NV = 6;

    bool is_free_flyer(const pinocchio::Model & model)
    {
      return model.njoints > 1 && model.joints[1].shortname() == "JointModelFreeFlyer";
    }
  } // namespace

  JointSpace::JointSpace(const pinocchio::Model & model)
  : floating_base(is_free_flyer(model))
  {
    for (int joint = floating_base ? 2 : 1; joint < model.njoints; ++joint)
    {
      if (model.joints[joint].nq() != 1 || model.joints[joint].nv() != 1)
        throw std::invalid_argument(
          "joint '" + model.names[joint] + "' is not a 1-DoF joint; jacomp supports revolute and prismatic joints");
      idx_q.push_back(model.joints[joint].idx_q());
      idx_v.push_back(model.joints[joint].idx_v());
    }
    n = static_cast<Eigen::Index>(idx_q.size());
  }

  TaskStack::TaskStack(
    const pinocchio::Model & model,
    std::vector<std::shared_ptr<Task>> tasks,
    std::vector<std::shared_ptr<Constraint>> constraints,
    int support)
  : model_(model)
  , data_(model)
  , joints_(model)
  , tasks_(std::move(tasks))
  , constraints_(std::move(constraints))
  {
    if (tasks_.empty())
      throw std::invalid_argument("a stack needs at least one task");
    std::vector<Task *> items;
    for (const auto & task : tasks_)
    {
      if (!task)
        throw std::invalid_argument("a task is null");
      items.push_back(task.get());
      m_t_ += task->dim();
    }
    for (const auto & constraint : constraints_)
    {
      if (!constraint)
        throw std::invalid_argument("a constraint is null");
      items.push_back(constraint->task().get());
      m_c_ += constraint->dim();
    }
    if (m() > joints_.n)
      throw std::invalid_argument(
        std::to_string(m()) + " task and constraint rows exceed the " + std::to_string(joints_.n)
        + " joints; the method needs m <= n (Sec. II)");
    for (Task * item : items)
    {
      needs_com_ = needs_com_ || item->needs_com();
      const int frame = item->frame_id();
      if (frame >= static_cast<int>(model.nframes))
        throw std::invalid_argument("task '" + item->name() + "' reads a frame this model does not have");
      if (frame >= 0 && std::find(frame_ids_.begin(), frame_ids_.end(), frame) == frame_ids_.end())
        frame_ids_.push_back(frame);
    }
    std::sort(frame_ids_.begin(), frame_ids_.end());
    gain_p_.resize(m_t_);
    gain_d_.resize(m_t_);
    Eigen::Index row = 0;
    for (const auto & task : tasks_)
    {
      gain_p_.segment(row, task->dim()) = task->gain_p();
      gain_d_.segment(row, task->dim()) = task->gain_d();
      row += task->dim();
    }
    damped_ = (gain_d_.array() != 0.0).any();
    J_full_ = Eigen::MatrixXd::Zero(m(), model.nv);
    J_ = Eigen::MatrixXd::Zero(m(), joints_.n);
    rhs_ = Eigen::VectorXd::Zero(m());
    x_err_ = Eigen::VectorXd::Zero(m_t_);
    xdot_d_ = Eigen::VectorXd::Zero(m_t_);
    xdot_a_ = Eigen::VectorXd::Zero(m_t_);
    support_columns_ = Eigen::VectorXi::Zero(joints_.n);
    if (joints_.floating_base && support < 0)
      throw std::invalid_argument("a floating base needs the support frame held by the ground");
    if (set_support(support) != Status::OK)
      throw std::invalid_argument(
        joints_.floating_base ? "unknown support frame" : "a fixed base takes no support frame");
  }

  Status TaskStack::set_support(int frame_id)
  {
    if (!joints_.floating_base)
      return frame_id < 0 ? Status::OK : Status::INVALID_ARGUMENT;
    if (frame_id < 0 || frame_id >= static_cast<int>(model_.nframes))
      return Status::INVALID_ARGUMENT;
    // the joints that move the support frame (those supporting its joint), in the joint space
    support_columns_count_ = 0;
    for (const auto joint : model_.supports[model_.frames[frame_id].parentJoint])
      if (joint > 1) // not the universe nor the free-flyer
        support_columns_[support_columns_count_++] = model_.joints[joint].idx_v() - FLOATING_BASE_NV;
    support_ = frame_id;
    return Status::OK;
  }

  void TaskStack::kinematics(const Eigen::Ref<const Eigen::VectorXd> & q)
  {
    if (needs_com_) // also computes the joint Jacobians
      pinocchio::jacobianCenterOfMass(model_, data_, q, false);
    else
      pinocchio::computeJointJacobians(model_, data_, q);
    for (const int frame : frame_ids_)
      pinocchio::updateFramePlacement(model_, data_, static_cast<pinocchio::FrameIndex>(frame));
  }

  void TaskStack::capture_targets()
  {
    for (const auto & task : tasks_)
      if (!task->has_target())
        task->capture_target(data_);
    targets_ready_ = true;
  }

  void TaskStack::release_targets()
  {
    for (const auto & task : tasks_)
      task->release_target();
    targets_ready_ = false;
  }

  void TaskStack::update(const Eigen::Ref<const Eigen::VectorXd> & q_a, const Eigen::Ref<const Eigen::VectorXd> & v_a)
  {
    kinematics(q_a);
    if (!targets_ready_)
      capture_targets();
    Eigen::Index row = 0;
    for (const auto & task : tasks_)
    {
      const Eigen::Index dim = task->dim();
      task->jacobian(model_, data_, J_full_.middleRows(row, dim));
      task->error(data_, x_err_.segment(row, dim));
      xdot_d_.segment(row, dim) = task->target_velocity();
      row += dim;
    }
    for (const auto & constraint : constraints_)
    {
      const Eigen::Index dim = constraint->dim();
      constraint->task()->jacobian(model_, data_, J_full_.middleRows(row, dim));
      rhs_.segment(row, dim) = constraint->velocity();
      row += dim;
    }
    if (damped_) // Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a), with ẋ_a = J(q_a) q̇_a
    {
      xdot_a_.noalias() = J_full_.topRows(m_t_) * v_a;
      rhs_.head(m_t_) = gain_p_.cwiseProduct(x_err_) + gain_d_.cwiseProduct(xdot_d_) - gain_d_.cwiseProduct(xdot_a_);
    }
    else
      rhs_.head(m_t_) = gain_p_.cwiseProduct(x_err_);
    if (joints_.floating_base)
      eliminate_base();
    else
      J_ = J_full_;
  }

  void TaskStack::eliminate_base()
  {
    // S_b^-1 = Ad(bMo) for a free-flyer; S is data.J on the joints supporting the frame (zero
    // elsewhere), so J = J_full P with P = [-S_b^-1 S_j; I]: only the support's columns change
    const Eigen::Matrix<double, 6, 6> base_action = data_.oMi[1].inverse().toActionMatrix();
    J_ = J_full_.rightCols(joints_.n);
    for (int c = 0; c < support_columns_count_; ++c)
    {
      const int j = support_columns_[c];
      const Eigen::Matrix<double, 6, 1> base_velocity = -(base_action * data_.J.col(FLOATING_BASE_NV + j));
      J_.col(j).noalias() += J_full_.leftCols<FLOATING_BASE_NV>() * base_velocity;
    }
  }
} // namespace jacomp
