// The C++ core checked by its defining properties (run by ctest).
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/spatial.hpp>

#include "check.hpp"
#include "jacomp/com-task.hpp"
#include "jacomp/compensator.hpp"
#include "jacomp/damping.hpp"
#include "jacomp/frame-task.hpp"
#include "models.hpp"

using namespace jacomp;
using jacomp_test::configuration;

namespace
{
  Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, unsigned seed)
  {
    std::srand(seed);
    return Eigen::MatrixXd::Random(rows, cols);
  }

  double exact_condition_1(const Eigen::MatrixXd & G)
  {
    const Eigen::MatrixXd inverse = G.inverse();
    return G.cwiseAbs().colwise().sum().maxCoeff() * inverse.cwiseAbs().colwise().sum().maxCoeff();
  }

  std::shared_ptr<Compensator> manipulator_compensator(
    const pinocchio::Model & model, std::shared_ptr<FrameTask> task, const JointLimits & limits)
  {
    return std::make_shared<Compensator>(model, std::vector<std::shared_ptr<Task>>{task},
                                         std::vector<std::shared_ptr<Constraint>>{}, SRInverse(), limits);
  }
} // namespace

TEST_CASE("SR-inverse: the closed form, the augmented least squares, the condition estimate")
{
  const Eigen::MatrixXd J = random_matrix(5, 12, 1);
  const Eigen::VectorXd rhs = random_matrix(5, 1, 2);
  const double k = 1e-3;
  SRInverse inverse(k);
  inverse.resize(5, 12);
  Eigen::VectorXd v(12);
  const InverseSolution solution = inverse.solve(J, rhs, v);
  CHECK(solution.status == Status::OK);
  const Eigen::MatrixXd G = J * J.transpose() + k * Eigen::MatrixXd::Identity(5, 5);
  CHECK_CLOSE(v, J.transpose() * G.ldlt().solve(rhs), 1e-12);
  // eq. (15) with W = I: min |J q - rhs|^2 + k |q|^2
  const Eigen::MatrixXd normal = J.transpose() * J + k * Eigen::MatrixXd::Identity(12, 12);
  CHECK_CLOSE(v, normal.ldlt().solve(J.transpose() * rhs), 1e-10);
  // dpocon's estimate is a lower bound of the 1-norm condition, within a factor m
  const double exact = exact_condition_1(G);
  CHECK(solution.condition <= exact * (1 + 1e-12));
  CHECK(solution.condition >= exact / 5);
  // k -> 0: the pseudoinverse
  SRInverse tiny(1e-14);
  tiny.resize(5, 12);
  PseudoInverse pseudo;
  pseudo.resize(5, 12);
  Eigen::VectorXd q_tiny(12), q_pseudo(12);
  tiny.solve(J, rhs, q_tiny);
  CHECK(pseudo.solve(J, rhs, q_pseudo).status == Status::OK);
  CHECK_CLOSE(q_tiny, q_pseudo, 1e-10);
}

TEST_CASE("pseudoinverse: J J^# rhs = rhs, and singular Jacobians are refused")
{
  Eigen::MatrixXd J = random_matrix(4, 7, 3);
  const Eigen::VectorXd rhs = random_matrix(4, 1, 4);
  PseudoInverse pseudo(1e12);
  pseudo.resize(4, 7);
  Eigen::VectorXd v(7);
  CHECK(pseudo.solve(J, rhs, v).status == Status::OK);
  CHECK_CLOSE(J * v, rhs, 1e-12);
  J.row(3) = J.row(2); // rank loss
  const InverseSolution singular = pseudo.solve(J, rhs, v);
  CHECK(singular.status == Status::SINGULAR_JACOBIAN);
  CHECK(singular.limit == 1e12);
  SRInverse undamped(0.0);
  undamped.resize(4, 7);
  CHECK(undamped.solve(Eigen::MatrixXd::Zero(4, 7), rhs, v).status == Status::SINGULAR_JACOBIAN);
  // damped, the same rank-deficient J is fine
  SRInverse damped(1e-4);
  damped.resize(4, 7);
  CHECK(damped.solve(J, rhs, v).status == Status::OK);
}

TEST_CASE("damping policies: the weighting of their rule, SDLS bounded and equal to J^# for small steps")
{
  const Eigen::MatrixXd J = random_matrix(3, 6, 5);
  const Eigen::VectorXd rhs = random_matrix(3, 1, 6);
  const Eigen::VectorXd sigma = J.jacobiSvd().singularValues();
  const double w = sigma.prod();
  ManipulabilityDamping manipulability(2 * w, 0.01);
  manipulability.resize(3, 6);
  Eigen::VectorXd q1(6), q2(6);
  const InverseSolution solution = manipulability.solve(J, rhs, q1);
  CHECK(std::abs(solution.k - 0.01 * 0.25) < 1e-15);
  SRInverse reference(solution.k);
  reference.resize(3, 6);
  reference.solve(J, rhs, q2);
  CHECK_CLOSE(q1, q2, 0.0);
  SigmaMinDamping sigma_min(2 * sigma[2], 0.02);
  sigma_min.resize(3, 6);
  CHECK(std::abs(sigma_min.solve(J, rhs, q1).k - 0.02 * 0.75) < 1e-15);
  SigmaMinDamping inactive(0.5 * sigma[2], 0.02);
  inactive.resize(3, 6);
  CHECK(inactive.solve(J, rhs, q1).k == 0.0);

  const double T = 0.004;
  SelectivelyDampedLS sdls(T);
  sdls.resize(3, 6);
  PseudoInverse pseudo;
  pseudo.resize(3, 6);
  const Eigen::VectorXd small = 1e-3 * rhs;
  sdls.solve(J, small, q1);
  pseudo.solve(J, small, q2);
  CHECK_CLOSE(q1, q2, 1e-12);
  const Eigen::VectorXd large = 1e4 * rhs;
  const InverseSolution clamped = sdls.solve(J, large, q1);
  CHECK(std::isnan(clamped.k));
  CHECK((q1 * T).cwiseAbs().maxCoeff() <= M_PI / 4 * (1 + 1e-12));
}

TEST_CASE("frame and CoM Jacobians match finite differences on the configuration manifold")
{
  const pinocchio::Model model = jacomp_test::humanoid();
  pinocchio::Data data(model);
  auto frame = std::make_shared<FrameTask>(model, "rleg_effector_body", "xyz", "xyz");
  auto com = std::make_shared<ComTask>("xyz");
  for (unsigned seed = 1; seed <= 3; ++seed)
  {
    const Eigen::VectorXd q = configuration(model, 0.5, seed);
    pinocchio::jacobianCenterOfMass(model, data, q, false);
    pinocchio::updateFramePlacements(model, data);
    Eigen::MatrixXd J_frame(6, model.nv), J_com(3, model.nv), J_fd(6, model.nv), J_com_fd(3, model.nv);
    frame->jacobian(model, data, J_frame);
    com->jacobian(model, data, J_com);
    const pinocchio::SE3 placement = data.oMf[frame->frame_id()];
    const Eigen::Vector3d c = data.com[0];
    const double eps = 1e-7;
    pinocchio::Data moved(model);
    for (int i = 0; i < model.nv; ++i)
    {
      const Eigen::VectorXd q_plus = pinocchio::integrate(model, q, eps * Eigen::VectorXd::Unit(model.nv, i));
      pinocchio::framesForwardKinematics(model, moved, q_plus);
      J_fd.col(i).head<3>() = (moved.oMf[frame->frame_id()].translation() - placement.translation()) / eps;
      J_fd.col(i).tail<3>() =
        pinocchio::log3(Eigen::Matrix3d(moved.oMf[frame->frame_id()].rotation() * placement.rotation().transpose())) / eps;
      J_com_fd.col(i) = (pinocchio::centerOfMass(model, moved, q_plus) - c) / eps;
    }
    CHECK_CLOSE(J_frame, J_fd, 1e-5);
    CHECK_CLOSE(J_com, J_com_fd, 1e-5);
  }
}

TEST_CASE("the stack: the support frame held, J maps joint velocities to task velocities")
{
  const pinocchio::Model model = jacomp_test::humanoid();
  auto com = std::make_shared<ComTask>("xyz");
  auto sole = std::make_shared<FrameTask>(model, "rleg_effector_body", "xyz", "z");
  const int support = static_cast<int>(model.getFrameId("lleg_effector_body"));
  TaskStack stack(model, {com, sole}, {}, support);
  const Eigen::VectorXd q = configuration(model, 0.3, 7);
  stack.update(q, Eigen::VectorXd::Zero(model.nv));
  CHECK(stack.J().rows() == 7 && stack.J().cols() == model.nv - 6);
  const Eigen::VectorXd v_joints = random_matrix(model.nv - 6, 1, 8);
  // the base velocity that keeps the support still: S_b v_b + S_j q̇ = 0 (WORLD frame Jacobian)
  pinocchio::Data data(model);
  pinocchio::computeJointJacobians(model, data, q);
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(6, model.nv);
  pinocchio::getFrameJacobian(model, data, support, pinocchio::WORLD, S);
  Eigen::VectorXd v(model.nv);
  v.tail(model.nv - 6) = v_joints;
  v.head<6>() = -S.leftCols<6>().lu().solve(S.rightCols(model.nv - 6) * v_joints);
  CHECK((S * v).norm() < 1e-12);
  CHECK_CLOSE(stack.J_full() * v, stack.J() * v_joints, 1e-12);
  // a support switch: now the right sole is held
  CHECK(stack.set_support(static_cast<int>(model.getFrameId("rleg_effector_body"))) == Status::OK);
  CHECK(stack.set_support(-1) == Status::INVALID_ARGUMENT);
  stack.update(q, Eigen::VectorXd::Zero(model.nv));
  CHECK(stack.J().bottomRows(4).norm() < 1e-12); // the held sole cannot move
}

TEST_CASE("the compensator converges on a fixed-base arm with an ideal servo")
{
  // the sample arm's effector position has rank 2 only: x, y and the rotation about z
  const pinocchio::Model model = jacomp_test::manipulator();
  auto effector = std::make_shared<FrameTask>(model, "effector_body", "xy", "z");
  auto comp = manipulator_compensator(model, effector, JointLimits(model));
  const Eigen::VectorXd q_t = configuration(model, 0.4, 9);
  const Eigen::VectorXd v_t = Eigen::VectorXd::Zero(model.nv);
  pinocchio::Data data(model);
  pinocchio::framesForwardKinematics(model, data, q_t);
  const pinocchio::SE3 & start = data.oMf[effector->frame_id()];
  const pinocchio::SE3 target(
    Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix() * start.rotation(),
    start.translation() + Eigen::Vector3d(0.02, -0.01, 0.0));
  CHECK(effector->set_target(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Vector3d::Zero()) == Status::INVALID_ARGUMENT);
  CHECK(effector->set_target(target, Eigen::Vector3d::Zero()) == Status::OK);
  Eigen::VectorXd q_a = q_t;
  for (int k = 0; k < 2000; ++k) // 8 s at 4 ms, Γ_P = 5/s
  {
    CHECK(comp->step(q_t, v_t, q_a, Eigen::VectorXd::Zero(model.nv)) == Status::OK);
    q_a = comp->correction().q_d;
  }
  CHECK(comp->correction().x_err.norm() < 1e-6);
  CHECK(comp->dq().norm() > 1e-3);
  // deterministic: a second compensator on the same inputs gives the same bits
  auto again = manipulator_compensator(model, std::make_shared<FrameTask>(model, "effector_body", "xyz"), JointLimits(model));
  auto first = manipulator_compensator(model, std::make_shared<FrameTask>(model, "effector_body", "xyz"), JointLimits(model));
  const Eigen::VectorXd q_off = configuration(model, 0.4, 10);
  first->step(q_t, v_t, q_off, v_t);
  again->step(q_t, v_t, q_off, v_t);
  first->step(q_t, v_t, q_a, v_t);
  again->step(q_t, v_t, q_a, v_t);
  CHECK((first->correction().q_d.array() == again->correction().q_d.array()).all());
}

TEST_CASE("failed steps change nothing and say why")
{
  const pinocchio::Model model = jacomp_test::manipulator();
  auto effector = std::make_shared<FrameTask>(model, "effector_body", "xyz");
  auto comp = manipulator_compensator(model, effector, JointLimits(model));
  const Eigen::VectorXd q_t = configuration(model, 0.4, 11), zero = Eigen::VectorXd::Zero(model.nv);
  Eigen::VectorXd q_a = configuration(model, 0.4, 12);
  CHECK(comp->step(q_t, zero, q_a, zero) == Status::OK);
  const Eigen::VectorXd dq = comp->dq();
  q_a[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(comp->step(q_t, zero, q_a, zero) == Status::NON_FINITE_INPUT);
  CHECK(comp->step(q_t, zero, Eigen::VectorXd::Zero(3), zero) == Status::SHAPE_MISMATCH);
  Eigen::VectorXd beyond = q_t;
  beyond[1] = 4.0; // the limits are +-3.14
  CHECK(comp->step(beyond, zero, q_t, zero) == Status::REFERENCE_BEYOND_LIMIT);
  CHECK(comp->failure().joint == 1 && comp->failure().limit == model.upperPositionLimit[1]);
  Eigen::VectorXd huge = zero;
  huge[3] = 2.0 * MAX_MAGNITUDE; // finite, but no robot's velocity
  CHECK(comp->step(q_t, zero, q_t, huge) == Status::INPUT_OUT_OF_RANGE);
  beyond[1] = 2.0 * MAX_MAGNITUDE; // beyond a limit and the magnitude: the limit is named, as in Python
  CHECK(comp->step(beyond, zero, q_t, zero) == Status::REFERENCE_BEYOND_LIMIT);
  CHECK((comp->dq().array() == dq.array()).all());

  // the "raise" policy, on the first step: the captured target is released again
  Eigen::VectorXd slow = Eigen::VectorXd::Constant(model.nv, 1e-6);
  auto held = std::make_shared<FrameTask>(model, "effector_body", "xyz");
  auto strict = manipulator_compensator(
    model, held, JointLimits(Eigen::VectorXd::Constant(model.nv, -3.0), Eigen::VectorXd::Constant(model.nv, 3.0), slow, LimitPolicy::RAISE));
  CHECK(held->set_target(Eigen::Vector3d(0.3, 0.2, 0.4), Eigen::Vector3d::Zero()) == Status::OK);
  CHECK(strict->step(q_t, zero, configuration(model, 0.4, 13), zero) == Status::JOINT_LIMIT_EXCEEDED);
  CHECK(strict->failure().kind == LimitKind::VELOCITY && strict->failure().limit == 1e-6);
  CHECK(strict->dq().norm() == 0.0);
  auto captured = std::make_shared<FrameTask>(model, "effector_body", "xyz");
  auto strict_captured = manipulator_compensator(
    model, captured, JointLimits(Eigen::VectorXd::Constant(model.nv, -3.0), Eigen::VectorXd::Constant(model.nv, 3.0), slow, LimitPolicy::RAISE));
  CHECK(strict_captured->step(q_t, zero, configuration(model, 0.4, 13), zero) == Status::OK); // holds: no motion
  CHECK(captured->has_target());
  strict_captured->reset();
  CHECK(!captured->has_target());
}

TEST_CASE("the scale policy keeps every command within the limits")
{
  const pinocchio::Model model = jacomp_test::manipulator();
  const Eigen::VectorXd q_t = configuration(model, 0.4, 14), zero = Eigen::VectorXd::Zero(model.nv);
  // position limits: four joints within 0.01 rad of q_t, two free; the free ones make up
  Eigen::VectorXd lower = q_t.array() - 0.01, upper = q_t.array() + 0.01;
  lower.head(2).setConstant(-3.0), upper.head(2).setConstant(3.0);
  const Eigen::VectorXd fast = Eigen::VectorXd::Constant(model.nv, 10.0);
  auto effector = std::make_shared<FrameTask>(model, "effector_body", "xy");
  auto comp = manipulator_compensator(model, effector, JointLimits(lower, upper, fast));
  CHECK(effector->set_target(Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d::Zero()) == Status::OK);
  Eigen::VectorXd q_a = q_t;
  for (int k = 0; k < 500; ++k)
  {
    CHECK(comp->step(q_t, zero, q_a, zero) == Status::OK);
    const Correction & c = comp->correction();
    CHECK((c.q_d.array() >= lower.array()).all() && (c.q_d.array() <= upper.array()).all());
    q_a = c.q_d;
  }
  CHECK(comp->dq().head(2).cwiseAbs().maxCoeff() > 0.02);
  CHECK(comp->dq().tail(4).cwiseAbs().maxCoeff() <= 0.01 + 1e-12);

  // the scale: the largest s in [0, 1] for q_t + Δq + T s q̇_c and q̇_t + s q̇_c, direction kept
  const JointLimits limits(Eigen::Vector3d(-1.0, -1.0, -1.0), Eigen::Vector3d(1.0, 1.0, 0.2), Eigen::Vector3d(0.5, 10, 100));
  Eigen::Vector3d v_c(1.0, -2.0, 50.0), dq_new, q_d, v_d;
  const Eigen::Vector3d q_0 = Eigen::Vector3d::Zero(), dq(0.0, 0.0, 0.1);
  double s = 0.0;
  Failure failure;
  CHECK(limits.apply(q_0, q_0, dq, v_c, 0.004, dq_new, q_d, v_d, s, failure) == Status::OK);
  CHECK(std::abs(s - 0.5) < 1e-15); // joint 2 reaches 0.2 at s = 0.1 / (50 T) = 0.5, joint 0 0.5 rad/s at s = 0.5
  CHECK_CLOSE(v_c, Eigen::Vector3d(0.5, -1.0, 25.0), 1e-15);
  CHECK_CLOSE(q_d, Eigen::Vector3d(0.002, -0.004, 0.2), 1e-15);
  CHECK_CLOSE(dq_new, q_d, 0.0);
}

TEST_CASE("the Lyapunov limiter: the derived bound of eq. (14) by hand")
{
  LyapunovLimiter limiter(Eigen::VectorXd::Constant(2, 100.0), Eigen::VectorXd::Constant(2, 10.0));
  const Eigen::Vector2d q_e(0.1, -0.2), v_a(0.5, 0.0), v_t(0.0, 0.0);
  // joint 0: b = 10 * 0.25 / (100 * 0.1) + 2 * 0.5 = 1.25, q̇_c = 2.5 > 0 capped to α = 0.5
  CHECK(std::abs(limiter.scale(Eigen::Vector2d(2.5, 0.0), q_e, v_a, v_t) - 0.5) < 1e-15);
  CHECK(limiter.scale(Eigen::Vector2d(1.0, 0.0), q_e, v_a, v_t) == 1.0);
  // joint 1: sign -1, b = 0: any q̇_c < 0 breaks it, α = 0
  CHECK(limiter.scale(Eigen::Vector2d(0.0, -1.0), q_e, v_a, v_t) == 0.0);
  CHECK(limiter.scale(Eigen::Vector2d(0.0, 1.0), q_e, v_a, v_t) == 1.0);
}

int main() { return jacomp_test::run_all(); }

TEST_CASE("a measured base quaternion must have norm 1")
{
  const pinocchio::Model model = jacomp_test::humanoid();
  auto com = std::make_shared<ComTask>("xy");
  Compensator comp(model, {com}, {}, SRInverse(), JointLimits(model), std::nullopt,
                   {DEFAULT_T, 0.0, static_cast<int>(model.getFrameId("lleg_effector_body"))});
  Eigen::VectorXd q_a = configuration(model, 0.1, 14);
  const Eigen::VectorXd q_t = q_a.tail(model.nq - 7), v_t = Eigen::VectorXd::Zero(model.nv - 6),
                        v_a = Eigen::VectorXd::Zero(model.nv);
  CHECK(comp.step(q_t, v_t, q_a, v_a) == Status::OK);
  q_a.segment<4>(3) *= 1.0 + 2.0 * QUATERNION_TOLERANCE;
  CHECK(comp.step(q_t, v_t, q_a, v_a) == Status::INVALID_QUATERNION);
  q_a.segment<4>(3).setZero();
  CHECK(comp.step(q_t, v_t, q_a, v_a) == Status::INVALID_QUATERNION);
  q_a.segment<4>(3) = Eigen::Vector4d(0.0, 0.0, 0.0, 1.0 + 0.5 * QUATERNION_TOLERANCE); // an estimator's rounding
  CHECK(comp.step(q_t, v_t, q_a, v_a) == Status::OK);
}
