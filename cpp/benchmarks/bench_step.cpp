// The cost of one compensator step in C++ (µs of the thread's CPU time, median over batches of
// 50 steps: the machine may be shared, and wall time would count a preempted batch), for
// benchmarks/step.py.
//
//   jacomp_bench_step CASE_FILE
//
// A case file has one item per line: `model PATH` (Pinocchio text, pin.Model.saveToText),
// `support FRAME`, `com AXES`, `frame NAME AXES [ANGULAR]`, `constraint NAME AXES [ANGULAR]`,
// `q_t VALUES...`, `q_a VALUES...` (joint space and configuration), `runs N`. It prints
// `step_us <median>`, `floor_us <median>` and the first correction's q_d, for a check against
// the Python step.
//
// The floor is issue 10's: the same rows solved with nothing but Pinocchio and Eigen in the same
// process — the kinematics (CoM and joint Jacobians, the frames' placements), the rows stacked
// whole (the support's 6 with them, not eliminated), J^T (J J^T + k I)^-1 rhs by a preallocated
// LLT, the integration — without the compensator's checks, condition estimate and limits.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Cholesky>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>

#include "jacomp/com-task.hpp"
#include "jacomp/compensator.hpp"
#include "jacomp/frame-task.hpp"
#include "jacomp/model-io.hpp"

using namespace jacomp;

namespace
{
  double thread_seconds()
  {
    timespec now;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
  }

  /// One stacked row block of the floor: the CoM (frame -1) or a frame, in selected rows 0..5.
  struct FloorBlock
  {
    int frame;
    std::vector<int> rows;
  };

  /// The floor: the same problem as the compensator's, with Pinocchio and Eigen alone.
  class Floor
  {
  public:
    Floor(const pinocchio::Model & model, std::vector<FloorBlock> blocks, double k, double T)
    : model_(model), data_(model), blocks_(std::move(blocks)), k_(k), T_(T)
    {
      Eigen::Index m = 0;
      for (const auto & block : blocks_)
        m += static_cast<Eigen::Index>(block.rows.size());
      J_.setZero(m, model.nv);
      frame_J_.setZero(6, model.nv);
      rhs_.setZero(m);
      y_.setZero(m);
      A_.setZero(m, m);
      llt_ = Eigen::LLT<Eigen::MatrixXd>(m);
      v_.setZero(model.nv);
      dq_.setZero(model.nv);
    }

    void step(const Eigen::VectorXd & q)
    {
      pinocchio::jacobianCenterOfMass(model_, data_, q, false); // the joint Jacobians too
      Eigen::Index row = 0;
      for (const auto & block : blocks_)
      {
        if (block.frame < 0)
        {
          for (const int r : block.rows)
          {
            J_.row(row) = data_.Jcom.row(r);
            rhs_[row++] = -gain_ * data_.com[0][r]; // the target is the origin: a fixed number
          }
          continue;
        }
        const auto id = static_cast<pinocchio::FrameIndex>(block.frame);
        const pinocchio::SE3 & placement = pinocchio::updateFramePlacement(model_, data_, id);
        pinocchio::getFrameJacobian(model_, data_, id, pinocchio::LOCAL_WORLD_ALIGNED, frame_J_);
        for (const int r : block.rows)
        {
          J_.row(row) = frame_J_.row(r);
          rhs_[row++] = r < 3 ? -gain_ * placement.translation()[r] : 0.0;
        }
      }
      A_.noalias() = J_ * J_.transpose();
      A_.diagonal().array() += k_;
      llt_.compute(A_);
      y_ = rhs_;
      llt_.solveInPlace(y_);
      v_.noalias() = J_.transpose() * y_;
      dq_ += T_ * v_;
    }

    /// |(J J^T + k I) y - rhs| / |rhs| of the last step: the LLT solved the damped system.
    double residual() const { return (A_ * y_ - rhs_).norm() / rhs_.norm(); }

  private:
    static constexpr double gain_ = 5.0;
    const pinocchio::Model & model_;
    pinocchio::Data data_;
    std::vector<FloorBlock> blocks_;
    double k_, T_;
    Eigen::MatrixXd J_, frame_J_, A_;
    Eigen::VectorXd rhs_, y_, v_, dq_;
    Eigen::LLT<Eigen::MatrixXd> llt_;
  };

  std::vector<int> floor_rows(const std::string & linear, const std::string & angular)
  {
    std::vector<int> rows = parse_axes(linear, true);
    for (const int r : parse_axes(angular, true))
      rows.push_back(3 + r);
    return rows;
  }

  /// Median over batches of 50 calls of the thread's CPU time per call, µs.
  template<typename Step>
  double median_us(int runs, Step && step)
  {
    constexpr int batch = 50;
    std::vector<double> samples;
    for (int b = 0; b < std::max(1, runs / batch); ++b)
    {
      const double start = thread_seconds();
      for (int k = 0; k < batch; ++k)
        step();
      samples.push_back((thread_seconds() - start) * 1e6 / batch);
    }
    std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
    return samples[samples.size() / 2];
  }

  Eigen::VectorXd read_values(std::istringstream & line)
  {
    std::vector<double> values;
    for (double x; line >> x;)
      values.push_back(x);
    return Eigen::Map<Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  }
} // namespace

int main(int argc, char ** argv)
{
  if (argc != 2)
  {
    std::fprintf(stderr, "usage: %s CASE_FILE\n", argv[0]);
    return 2;
  }
  std::ifstream file(argv[1]);
  pinocchio::Model model;
  std::vector<std::string> lines;
  for (std::string text; std::getline(file, text);)
    lines.push_back(text);
  std::vector<std::shared_ptr<Task>> tasks;
  std::vector<std::shared_ptr<Constraint>> constraints;
  CompensatorOptions options;
  std::vector<FloorBlock> blocks;
  Eigen::VectorXd q_t, q_a;
  int runs = 20000;
  try
  {
    for (const std::string & text : lines) // the model first: tasks need it
    {
      std::istringstream line(text);
      std::string key, path;
      if (line >> key >> path && key == "model")
        model = model_from_file(path);
    }
    for (const std::string & text : lines)
    {
      std::istringstream line(text);
      std::string key, name, axes, angular;
      line >> key;
      if (key == "support" && line >> name)
      {
        options.support = static_cast<int>(model.getFrameId(name));
        blocks.push_back({options.support, {0, 1, 2, 3, 4, 5}});
      }
      else if (key == "com" && line >> axes)
      {
        tasks.push_back(std::make_shared<ComTask>(axes));
        blocks.push_back({-1, parse_axes(axes)});
      }
      else if ((key == "frame" || key == "constraint") && line >> name >> axes)
      {
        line >> angular;
        const std::string linear = axes == "-" ? "" : axes; // "-": no position rows
        blocks.push_back({static_cast<int>(model.getFrameId(name)), floor_rows(linear, angular)});
        auto task = std::make_shared<FrameTask>(model, name, linear, angular);
        if (key == "frame")
          tasks.push_back(task);
        else
          constraints.push_back(std::make_shared<Constraint>(task));
      }
      else if (key == "q_t")
        q_t = read_values(line);
      else if (key == "q_a")
        q_a = read_values(line);
      else if (key == "runs")
        line >> runs;
    }
    Compensator compensator(model, tasks, constraints, SRInverse(), JointLimits(model), std::nullopt, options);
    const Eigen::VectorXd v_t = Eigen::VectorXd::Zero(q_t.size()), v_a = Eigen::VectorXd::Zero(model.nv);
    if (compensator.step(q_t, v_t, q_a, v_a) != Status::OK)
    {
      std::fprintf(stderr, "the step failed: %s\n", to_string(compensator.failure().status));
      return 1;
    }
    const Eigen::VectorXd first = compensator.correction().q_d;
    Floor floor(model, blocks, DEFAULT_K, options.T);
    floor.step(q_a);
    if (!(floor.residual() < 1e-9)) // a floor that solves something else would measure nothing
    {
      std::fprintf(stderr, "the floor does not solve its rows: residual %g\n", floor.residual());
      return 1;
    }
    // alternated, so that a slower stretch of a shared machine weighs on both alike
    double step_us = 0.0, floor_us = 0.0;
    for (int round = 0; round < 2; ++round)
    {
      step_us += 0.5 * median_us(runs / 2, [&] { compensator.step(q_t, v_t, q_a, v_a); });
      floor_us += 0.5 * median_us(runs / 2, [&] { floor.step(q_a); });
    }
    std::printf(
      "step_us %.4f\nfloor_us %.4f\nrows %ld\nq_d", step_us, floor_us, static_cast<long>(compensator.stack().m()));
    for (Eigen::Index j = 0; j < first.size(); ++j)
      std::printf(" %.17g", first[j]);
    std::printf("\n");
  }
  catch (const std::exception & error)
  {
    std::fprintf(stderr, "%s\n", error.what());
    return 1;
  }
  return 0;
}
