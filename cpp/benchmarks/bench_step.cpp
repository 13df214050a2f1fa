// The cost of one compensator step in C++ (µs of the thread's CPU time, median over batches of
// 50 steps: the machine may be shared, and wall time would count a preempted batch), for
// benchmarks/step.py.
//
//   jacomp_bench_step CASE_FILE
//
// A case file has one item per line: `model PATH` (Pinocchio text, pin.Model.saveToText),
// `support FRAME`, `com AXES`, `frame NAME AXES [ANGULAR]`, `constraint NAME AXES [ANGULAR]`,
// `q_t VALUES...`, `q_a VALUES...` (joint space and configuration), `runs N`. It prints
// `step_us <median>` and the first correction's q_d, for a check against the Python step.
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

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
        options.support = static_cast<int>(model.getFrameId(name));
      else if (key == "com" && line >> axes)
        tasks.push_back(std::make_shared<ComTask>(axes));
      else if ((key == "frame" || key == "constraint") && line >> name >> axes)
      {
        line >> angular;
        auto task = std::make_shared<FrameTask>(model, name, axes == "-" ? "" : axes, angular);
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
    constexpr int batch = 50;
    std::vector<double> samples;
    for (int b = 0; b < std::max(1, runs / batch); ++b)
    {
      const double start = thread_seconds();
      for (int k = 0; k < batch; ++k)
        compensator.step(q_t, v_t, q_a, v_a);
      samples.push_back((thread_seconds() - start) * 1e6 / batch);
    }
    std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
    std::printf("step_us %.4f\nrows %ld\nq_d", samples[samples.size() / 2], static_cast<long>(compensator.stack().m()));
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
