// Jacobi Compensation in a 1 kHz loop: q_t from a jacomp trajectory file (CSV, format v1),
// q_a from a stub that a lab replaces by its robot; prints the step's timing at the end.
//
//   jacomp_loop_1khz MODEL TRAJECTORY.csv --support FRAME [--hold FRAME] [--com AXES]
//                    [--frame NAME:AXES] [--seconds S]
//
// MODEL is Pinocchio's text serialization of the robot (pin.Model.saveToText, e.g. of
// jacomp.load_robot("biped17").model): the model jacomp uses, description frames included.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "jacomp/com-task.hpp"
#include "jacomp/compensator.hpp"
#include "jacomp/frame-task.hpp"
#include "jacomp/model-io.hpp"

using namespace jacomp;
using Clock = std::chrono::steady_clock;

namespace
{
  /// A precalculated trajectory: samples of the joints (model order), the base pose (7, or
  /// none) and the planned CoM (3, or none).
  struct Trajectory
  {
    double T = 0.0; ///< sample period, s
    std::vector<Eigen::VectorXd> joints, base, com;
  };

  std::vector<std::string> split(const std::string & text)
  {
    std::vector<std::string> cells;
    std::stringstream stream(text);
    for (std::string cell; std::getline(stream, cell, ',');)
      cells.push_back(cell);
    return cells;
  }

  /// The CSV of docs/trajectory-format.md: comments, then a header row of t, the joints by name
  /// (any order), optionally base_x..base_qw, and plan_com_x..z among the plan_* columns.
  Trajectory read_csv(const std::string & path, const pinocchio::Model & model, const JointSpace & joints)
  {
    std::ifstream file(path);
    if (!file)
      throw std::invalid_argument("cannot read " + path);
    std::string line;
    while (std::getline(file, line) && line.rfind('#', 0) == 0)
      ;
    const std::vector<std::string> header = split(line);
    const int first = joints.floating_base ? 2 : 1;
    std::vector<int> joint_column(joints.n, -1), base_column(7, -1), com_column(3, -1);
    const char * base_names[] = {"base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw"};
    const char * com_names[] = {"plan_com_x", "plan_com_y", "plan_com_z"};
    for (size_t c = 0; c < header.size(); ++c)
    {
      for (Eigen::Index j = 0; j < joints.n; ++j)
        if (header[c] == model.names[first + j])
          joint_column[j] = static_cast<int>(c);
      for (int b = 0; b < 7; ++b)
        if (header[c] == base_names[b])
          base_column[b] = static_cast<int>(c);
      for (int a = 0; a < 3; ++a)
        if (header[c] == com_names[a])
          com_column[a] = static_cast<int>(c);
    }
    for (Eigen::Index j = 0; j < joints.n; ++j)
      if (joint_column[j] < 0)
        throw std::invalid_argument(path + ": no column for joint " + model.names[first + j]);
    const bool has_base = base_column[0] >= 0;
    const bool has_com = com_column[0] >= 0 && com_column[1] >= 0 && com_column[2] >= 0;
    if (joints.floating_base && !has_base)
      throw std::invalid_argument(path + ": a floating-base robot needs the base_* columns");
    Trajectory trajectory;
    std::vector<double> times;
    while (std::getline(file, line))
    {
      const std::vector<std::string> cells = split(line);
      times.push_back(std::stod(cells.at(0)));
      Eigen::VectorXd q(joints.n), base(7), com(3);
      for (Eigen::Index j = 0; j < joints.n; ++j)
        q[j] = std::stod(cells.at(joint_column[j]));
      trajectory.joints.push_back(q);
      if (has_base)
      {
        for (int b = 0; b < 7; ++b)
          base[b] = std::stod(cells.at(base_column[b]));
        trajectory.base.push_back(base);
      }
      if (has_com)
      {
        for (int a = 0; a < 3; ++a)
          com[a] = std::stod(cells.at(com_column[a]));
        trajectory.com.push_back(com);
      }
    }
    if (times.size() < 2)
      throw std::invalid_argument(path + ": fewer than two samples");
    trajectory.T = times[1] - times[0];
    return trajectory;
  }

  /// The robot's side of the loop. Here a servo of time constant 20 ms that follows q_d, with
  /// the base at its planned pose; on a robot: the encoders, the estimator, the drives.
  class RobotStub
  {
  public:
    RobotStub(const pinocchio::Model & model, const JointSpace & joints, double dt)
    : joints_(joints)
    , q_a_(pinocchio::neutral(model))
    , v_a_(Eigen::VectorXd::Zero(model.nv))
    , dt_(dt)
    {
    }
    void start(const Eigen::VectorXd & q_joints, const Eigen::VectorXd * base)
    {
      for (Eigen::Index j = 0; j < joints_.n; ++j)
        q_a_[joints_.idx_q[j]] = q_joints[j];
      if (base)
        q_a_.head<7>() = *base;
    }
    const Eigen::VectorXd & q_a() const { return q_a_; }
    const Eigen::VectorXd & v_a() const { return v_a_; }
    void command(const Eigen::VectorXd & q_d, const Eigen::VectorXd * base)
    {
      constexpr double tau = 0.02;
      for (Eigen::Index j = 0; j < joints_.n; ++j)
      {
        const double step = (q_d[j] - q_a_[joints_.idx_q[j]]) * dt_ / tau;
        q_a_[joints_.idx_q[j]] += step;
        v_a_[joints_.idx_v[j]] = step / dt_;
      }
      if (base)
        q_a_.head<7>() = *base;
    }

  private:
    const JointSpace & joints_;
    Eigen::VectorXd q_a_, v_a_;
    double dt_;
  };
} // namespace

int main(int argc, char ** argv)
{
  if (argc < 3)
  {
    std::fprintf(stderr, "usage: %s MODEL TRAJECTORY.csv --support FRAME [--hold FRAME] [--com AXES] "
                         "[--frame NAME:AXES] [--seconds S]\n", argv[0]);
    return 2;
  }
  try
  {
    const pinocchio::Model model = model_from_file(argv[1]);
    const JointSpace joints(model);
    std::vector<std::shared_ptr<Task>> tasks;
    std::vector<std::shared_ptr<Constraint>> constraints;
    std::shared_ptr<ComTask> com_task;
    CompensatorOptions options;
    options.T = 0.001; // 1 kHz
    double seconds = -1.0;
    for (int i = 3; i + 1 < argc; i += 2)
    {
      const std::string flag = argv[i], value = argv[i + 1];
      if (flag == "--support")
        options.support = static_cast<int>(model.getFrameId(value));
      else if (flag == "--hold")
        constraints.push_back(std::make_shared<Constraint>(std::make_shared<FrameTask>(model, value, "xyz", "xyz")));
      else if (flag == "--com")
        tasks.push_back(com_task = std::make_shared<ComTask>(value));
      else if (flag == "--frame")
      {
        const size_t colon = value.find(':');
        tasks.push_back(std::make_shared<FrameTask>(model, value.substr(0, colon), value.substr(colon + 1)));
      }
      else if (flag == "--seconds")
        seconds = std::stod(value);
      else
        throw std::invalid_argument("unknown option " + flag);
    }
    const Trajectory trajectory = read_csv(argv[2], model, joints);
    Compensator compensator(model, tasks, constraints, SRInverse(), JointLimits(model), std::nullopt, options);
    RobotStub robot(model, joints, options.T);
    robot.start(trajectory.joints[0], trajectory.base.empty() ? nullptr : &trajectory.base[0]);

    const double duration = (trajectory.joints.size() - 1) * trajectory.T;
    const long ticks = static_cast<long>((seconds > 0 ? std::min(seconds, duration) : duration) / options.T);
    std::vector<double> step_us(static_cast<size_t>(ticks)), late_us(static_cast<size_t>(ticks));
    Eigen::VectorXd q_t(joints.n), v_t(joints.n), base(7), com(3), com_velocity(3);
    // the CoM task follows the plan's CoM when the file has it (else it holds the first value)
    const bool follow_com = com_task && !trajectory.com.empty();
    Eigen::VectorXd x_d(com_task ? com_task->dim() : 0), xdot_d(com_task ? com_task->dim() : 0);
    const auto start = Clock::now();
    long failed = 0;
    for (long k = 0; k < ticks; ++k)
    {
      const auto deadline = start + std::chrono::microseconds(1000 * k);
      std::this_thread::sleep_until(deadline);
      const auto woke = Clock::now();
      // q_t at 1 kHz: linear between the file's samples (v_t their difference quotient)
      const double t = k * options.T;
      const size_t i = std::min(static_cast<size_t>(t / trajectory.T), trajectory.joints.size() - 2);
      const double u = t / trajectory.T - static_cast<double>(i);
      q_t = (1 - u) * trajectory.joints[i] + u * trajectory.joints[i + 1];
      v_t = (trajectory.joints[i + 1] - trajectory.joints[i]) / trajectory.T;
      const Eigen::VectorXd * planned_base = nullptr;
      if (!trajectory.base.empty())
      {
        base = (1 - u) * trajectory.base[i] + u * trajectory.base[i + 1];
        base.tail<4>().normalize();
        planned_base = &base;
      }
      if (follow_com)
      {
        com = (1 - u) * trajectory.com[i] + u * trajectory.com[i + 1];
        com_velocity = (trajectory.com[i + 1] - trajectory.com[i]) / trajectory.T;
        for (Eigen::Index r = 0; r < x_d.size(); ++r)
          x_d[r] = com[com_task->rows()[r]], xdot_d[r] = com_velocity[com_task->rows()[r]];
        com_task->set_target(x_d, xdot_d);
      }
      const Status status = compensator.step(q_t, v_t, robot.q_a(), robot.v_a());
      const auto done = Clock::now();
      if (status == Status::OK)
        robot.command(compensator.correction().q_d, planned_base);
      else
      {
        ++failed; // a lab falls back to q_t here
        robot.command(q_t, planned_base);
      }
      step_us[k] = std::chrono::duration<double, std::micro>(done - woke).count();
      late_us[k] = std::chrono::duration<double, std::micro>(woke - deadline).count();
    }
    std::vector<double> sorted = step_us;
    std::sort(sorted.begin(), sorted.end());
    const double late_max = *std::max_element(late_us.begin(), late_us.end());
    std::printf("%ld steps at 1 kHz (%.3f s of %s), %ld failed\n", ticks, ticks * options.T, argv[2], failed);
    std::printf("step: median %.2f us, 99%% %.2f us, max %.2f us; wake-up late by at most %.0f us\n",
                sorted[sorted.size() / 2], sorted[sorted.size() * 99 / 100], sorted.back(), late_max);
    std::printf("final |dq| %.6f rad, task error %.3f mm\n", compensator.dq().norm(),
                1e3 * compensator.correction().x_err.norm());
    return failed == 0 ? 0 : 1;
  }
  catch (const std::exception & error)
  {
    std::fprintf(stderr, "%s\n", error.what());
    return 1;
  }
}
