// The stack: concatenated Jacobian [J_t; J_c] and right-hand side [ẋ_c; c] (Sec. II).
#pragma once

#include <memory>
#include <vector>

#include "jacomp/constraint.hpp"
#include "jacomp/task.hpp"

namespace jacomp
{
  /// The actuated 1-DoF joints of a model (the paper's n), after the free-flyer if there is one.
  struct JointSpace
  {
    /// Throws std::invalid_argument for a joint other than a 1-DoF one (after the free-flyer).
    explicit JointSpace(const pinocchio::Model & model);
    bool floating_base;
    Eigen::Index n;
    std::vector<int> idx_q, idx_v;
  };

  /// Assembles tasks and constraints of one robot into J (m, n) and rhs (m), m = m_t + m_c
  /// (jacomp.stack.TaskStack).
  ///
  /// For a floating base the support frame's 6-D constraint S_b v_b + S_j q̇ = 0 is eliminated,
  /// so J = J_j - J_b S_b^-1 S_j acts through the joints only. `update` runs the kinematics at
  /// the measured state and fills J, rhs = [Γ_P Δx_c + Γ_D (ẋ_d - ẋ_a); c] and x_err in place.
  class TaskStack
  {
  public:
    /// ``support``: the support frame of a floating base (-1 for a fixed base). Throws
    /// std::invalid_argument for no task, more rows than joints, or a wrong support.
    TaskStack(
      const pinocchio::Model & model,
      std::vector<std::shared_ptr<Task>> tasks,
      std::vector<std::shared_ptr<Constraint>> constraints,
      int support = -1);

    const pinocchio::Model & model() const { return model_; }
    pinocchio::Data & data() { return data_; }
    const JointSpace & joints() const { return joints_; }
    const std::vector<std::shared_ptr<Task>> & tasks() const { return tasks_; }
    const std::vector<std::shared_ptr<Constraint>> & constraints() const { return constraints_; }
    Eigen::Index m() const { return m_t_ + m_c_; }
    Eigen::Index m_t() const { return m_t_; }

    int support() const { return support_; }
    /// Choose the support frame (floating base), e.g. at a change of stance foot.
    /// INVALID_ARGUMENT for a fixed base or an unknown frame; allocation-free.
    Status set_support(int frame_id);

    /// Run what the tasks need at q (nq): joint Jacobians, the used frames, the CoM.
    void kinematics(const Eigen::Ref<const Eigen::VectorXd> & q);
    bool targets_ready() const { return targets_ready_; }
    /// Tasks without a target hold their current value (after `kinematics`).
    void capture_targets();
    /// Tasks holding a captured value capture it again at the next `update`.
    void release_targets();
    /// Fill J, rhs and x_err at the measured state (q_a (nq), v_a (nv)).
    void update(const Eigen::Ref<const Eigen::VectorXd> & q_a, const Eigen::Ref<const Eigen::VectorXd> & v_a);

    /// The joint-space stacked Jacobian (m, n).
    const Eigen::MatrixXd & J() const { return J_; }
    /// The stacked Jacobian in Pinocchio's v (m, nv).
    const Eigen::MatrixXd & J_full() const { return J_full_; }
    /// [ẋ_c; c] (m).
    const Eigen::VectorXd & rhs() const { return rhs_; }
    /// Δx_c = x_d - x_a (m_t).
    const Eigen::VectorXd & x_err() const { return x_err_; }

  private:
    void eliminate_base();

    const pinocchio::Model & model_;
    pinocchio::Data data_;
    JointSpace joints_;
    std::vector<std::shared_ptr<Task>> tasks_;
    std::vector<std::shared_ptr<Constraint>> constraints_;
    std::vector<int> frame_ids_;
    bool needs_com_ = false, damped_ = false, targets_ready_ = false;
    Eigen::Index m_t_ = 0, m_c_ = 0;
    int support_ = -1, support_columns_count_ = 0;
    Eigen::VectorXd gain_p_, gain_d_;
    Eigen::MatrixXd J_full_, J_;
    Eigen::VectorXd rhs_, x_err_, xdot_d_, xdot_a_;
    Eigen::VectorXi support_columns_; ///< the joint-space columns of the support's joints (the first count)
  };
} // namespace jacomp
