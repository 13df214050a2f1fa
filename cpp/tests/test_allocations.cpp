// No heap allocation in step(): malloc and operator new are counted while steps run.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "check.hpp"
#include "jacomp/com-task.hpp"
#include "jacomp/compensator.hpp"
#include "jacomp/damping.hpp"
#include "jacomp/frame-task.hpp"
#include "models.hpp"

extern "C" void * __libc_malloc(size_t);
extern "C" void * __libc_calloc(size_t, size_t);
extern "C" void * __libc_realloc(void *, size_t);
extern "C" void * __libc_memalign(size_t, size_t);

namespace
{
  std::atomic<bool> counting{false};
  std::atomic<long> allocations{0};
  void count()
  {
    if (counting.load(std::memory_order_relaxed))
      allocations.fetch_add(1, std::memory_order_relaxed);
  }
} // namespace

// the executable's definitions take precedence over libc's for every library (Pinocchio too)
extern "C" void * malloc(size_t size)
{
  count();
  return __libc_malloc(size);
}
extern "C" void * calloc(size_t n, size_t size)
{
  count();
  return __libc_calloc(n, size);
}
extern "C" void * realloc(void * pointer, size_t size)
{
  count();
  return __libc_realloc(pointer, size);
}
extern "C" int posix_memalign(void ** out, size_t alignment, size_t size)
{
  count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;
}
extern "C" void * aligned_alloc(size_t alignment, size_t size)
{
  count();
  return __libc_memalign(alignment, size);
}
void * operator new(size_t size)
{
  count();
  if (void * p = __libc_malloc(size ? size : 1))
    return p;
  throw std::bad_alloc();
}
void operator delete(void * p) noexcept { std::free(p); }
void operator delete(void * p, size_t) noexcept { std::free(p); }

using namespace jacomp;

namespace
{
  // allocations counted over `steps` steps of a walking-like loop (targets and velocities set)
  long allocations_in_steps(Compensator & comp, const pinocchio::Model & model, Task & task, Constraint * constraint)
  {
    const JointSpace joints(model);
    Eigen::VectorXd q_a = jacomp_test::configuration(model, 0.2, 3);
    Eigen::VectorXd q_t(joints.n), v_t = Eigen::VectorXd::Constant(joints.n, 0.01);
    for (Eigen::Index j = 0; j < joints.n; ++j)
      q_t[j] = q_a[joints.idx_q[j]];
    const Eigen::VectorXd v_a = Eigen::VectorXd::Constant(model.nv, 0.02);
    const Eigen::VectorXd x_d = Eigen::VectorXd::Constant(task.dim(), 0.1), xdot_d = Eigen::VectorXd::Zero(task.dim());
    const Eigen::VectorXd c = Eigen::VectorXd::Constant(constraint ? constraint->dim() : 0, 1e-3);
    CHECK(comp.step(q_t, v_t, q_a, v_a) == Status::OK); // the first step captures: not counted
    allocations = 0;
    counting = true;
    for (int k = 0; k < 100; ++k)
    {
      if (k == 50)
        task.set_target(x_d, xdot_d);
      if (constraint)
        constraint->set_velocity(c);
      comp.step(q_t, v_t, q_a, v_a);
      q_a[q_a.size() - 1] += 1e-4;
    }
    comp.reset(comp.dq());
    comp.step(q_t, v_t, q_a, v_a);
    counting = false;
    return allocations.load();
  }
} // namespace

TEST_CASE("no allocation in step: floating base, CoM + sole, a held sole, every inverse")
{
  const pinocchio::Model model = jacomp_test::humanoid();
  const int left = static_cast<int>(model.getFrameId("lleg_effector_body"));
  const double T = DEFAULT_T;
  const SRInverse sr;
  const PseudoInverse pseudo;
  const ManipulabilityDamping manipulability(1.0, 1e-3);
  const SigmaMinDamping sigma_min(1.0, 1e-3);
  const SelectivelyDampedLS sdls(T);
  const Inverse * inverses[] = {&sr, &pseudo, &manipulability, &sigma_min, &sdls};
  for (const Inverse * inverse : inverses)
  {
    auto com = std::make_shared<ComTask>("xyz");
    auto sole = std::make_shared<FrameTask>(model, "rleg_effector_body", "xyz");
    CompensatorOptions options;
    options.support = left;
    options.posture_gain = 0.5;
    Compensator comp(model, {com, sole}, {}, *inverse, JointLimits(model), std::nullopt, options);
    const long single = allocations_in_steps(comp, model, *com, nullptr);
    CHECK(single == 0);

    auto com2 = std::make_shared<ComTask>("xy");
    auto held = std::make_shared<Constraint>(std::make_shared<FrameTask>(model, "rleg_effector_body", "xyz", "xyz"));
    LyapunovLimiter limiter(Eigen::VectorXd::Constant(model.nv - 6, 3000.0), Eigen::VectorXd::Constant(model.nv - 6, 30.0));
    Compensator double_support(model, {com2}, {held}, *inverse, JointLimits(model), limiter, options);
    const long held_sole = allocations_in_steps(double_support, model, *com2, held.get());
    CHECK(held_sole == 0);
    if (single || held_sole)
      std::printf("  %ld and %ld allocations\n", single, held_sole);
  }
}

TEST_CASE("no allocation in step: joints blocked at a limit (the second solve)")
{
  const pinocchio::Model model = jacomp_test::manipulator();
  auto effector = std::make_shared<FrameTask>(model, "effector_body", "xyz");
  Eigen::VectorXd q = jacomp_test::configuration(model, 0.2, 3);
  Eigen::VectorXd lower = q.array() - 1e-9, upper = q.array() + 1e-9;
  lower[0] = -3.0, upper[0] = 3.0;
  Compensator comp(model, {effector}, {}, SRInverse(), JointLimits(lower, upper, Eigen::VectorXd::Constant(6, 10.0)));
  CHECK(allocations_in_steps(comp, model, *effector, nullptr) == 0);
  // the blocked joints were taken out of the solution: only the free one moved
  CHECK(std::abs(comp.dq()[0]) > 0.0);
  CHECK(comp.dq().tail(5).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("the counter counts")
{
  counting = true;
  allocations = 0;
  Eigen::VectorXd * heap = new Eigen::VectorXd(100);
  counting = false;
  CHECK(allocations.load() >= 2); // the object and its coefficients
  delete heap;
}

int main() { return jacomp_test::run_all(); }
