// jacomp_core._core: nanobind bindings of the C++ core, one section per header.
#include <cstring>

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "jacomp/com-task.hpp"
#include "jacomp/compensator.hpp"
#include "jacomp/damping.hpp"
#include "jacomp/frame-task.hpp"
#include "jacomp/model-io.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace jacomp;

namespace
{
  using Vector = Eigen::Ref<const Eigen::VectorXd>;
  using Array = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

  /// A new NumPy array holding a copy of ``x`` (the Python API returns copies).
  nb::object copy(const Eigen::VectorXd & x)
  {
    double * data = new double[static_cast<size_t>(x.size() ? x.size() : 1)];
    std::memcpy(data, x.data(), sizeof(double) * static_cast<size_t>(x.size()));
    nb::capsule owner(data, [](void * p) noexcept { delete[] static_cast<double *>(p); });
    return nb::cast(Array(data, {static_cast<size_t>(x.size())}, owner), nb::rv_policy::move);
  }

  using Output = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
  using Buffer = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
  using Rotation = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;
  using VectorMap = Eigen::Map<const Eigen::VectorXd>;

  VectorMap map(const Buffer & buffer) { return VectorMap(buffer.data(), static_cast<Eigen::Index>(buffer.shape(0))); }

  /// NumPy buffers that the Python tasks and constraints write in place (their targets x_d, ẋ_d,
  /// R_d and velocities c), bound once and read by `step_into` before each step: the sends of one
  /// sample in one call instead of one per task. The buffers stay alive as long as the feed.
  struct Feed
  {
    struct Target
    {
      std::shared_ptr<Task> task;
      Buffer x_d, xdot_d;
    };
    struct Placement
    {
      std::shared_ptr<FrameTask> task;
      Buffer rows, xdot_d; // rows: x_d in the selected rows, the position rows first
      Rotation rotation;
      std::vector<int> linear; // the position axes of the selected rows
    };
    struct Velocity
    {
      std::shared_ptr<Constraint> constraint;
      Buffer c;
    };
    std::vector<Target> targets;
    std::vector<Placement> placements;
    std::vector<Velocity> velocities;

    Status send() const
    {
      for (const Target & t : targets)
        if (const Status s = t.task->set_target(map(t.x_d), map(t.xdot_d)); s != Status::OK)
          return s;
      for (const Placement & p : placements)
      {
        Eigen::Vector3d translation = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < p.linear.size(); ++i)
          translation[p.linear[i]] = p.rows.data()[i];
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> rotation(p.rotation.data());
        if (const Status s = p.task->set_target(pinocchio::SE3(Eigen::Matrix3d(rotation), translation), map(p.xdot_d));
            s != Status::OK)
          return s;
      }
      for (const Velocity & v : velocities)
        if (const Status s = v.constraint->set_velocity(map(v.c)); s != Status::OK)
          return s;
      return Status::OK;
    }
  };

  /// One step; on success its correction written into ``out``, a float64 vector of
  /// 4 n + m_t + nq + nv + 3 (q_d, v_d, dq, v_c, x_err, the q_a and v_a it was computed at, then
  /// condition, v_c_norm, scale): one call per sample from Python, whose arrays are views of one
  /// copy of ``out`` (a NumPy export per array costs more than the step).
  Status step_into(
    Compensator & compensator, const Buffer & q_t_in, const Buffer & v_t_in, const Buffer & q_a_in,
    const Buffer & v_a_in, Output out, const Feed * feed)
  {
    if (feed != nullptr)
      if (const Status sent = feed->send(); sent != Status::OK)
        return sent;
    const VectorMap q_t = map(q_t_in), v_t = map(v_t_in), q_a = map(q_a_in), v_a = map(v_a_in);
    const Status status = compensator.step(q_t, v_t, q_a, v_a);
    if (status != Status::OK)
      return status;
    const Correction & c = compensator.correction();
    const Eigen::Index size = 4 * c.q_d.size() + c.x_err.size() + q_a.size() + v_a.size() + 3;
    if (static_cast<Eigen::Index>(out.shape(0)) != size)
      return Status::INVALID_ARGUMENT;
    Eigen::Map<Eigen::VectorXd> o(out.data(), size);
    o << c.q_d, c.v_d, c.dq, c.v_c, c.x_err, q_a, v_a, c.condition, c.v_c_norm, c.scale;
    return Status::OK;
  }
} // namespace

NB_MODULE(_core, m)
{
  m.doc() = "The C++ core of jacomp (Jacobi Compensation on Pinocchio): see jacomp_core and docs/core.md.";

  // status.hpp
  nb::enum_<Status>(m, "Status")
    .value("OK", Status::OK)
    .value("SHAPE_MISMATCH", Status::SHAPE_MISMATCH)
    .value("NON_FINITE_INPUT", Status::NON_FINITE_INPUT)
    .value("REFERENCE_BEYOND_LIMIT", Status::REFERENCE_BEYOND_LIMIT)
    .value("SINGULAR_JACOBIAN", Status::SINGULAR_JACOBIAN)
    .value("NON_FINITE_RESULT", Status::NON_FINITE_RESULT)
    .value("JOINT_LIMIT_EXCEEDED", Status::JOINT_LIMIT_EXCEEDED)
    .value("INVALID_ARGUMENT", Status::INVALID_ARGUMENT)
    .value("INPUT_OUT_OF_RANGE", Status::INPUT_OUT_OF_RANGE)
    .value("INVALID_QUATERNION", Status::INVALID_QUATERNION);
  nb::enum_<LimitKind>(m, "LimitKind")
    .value("POSITION", LimitKind::POSITION)
    .value("VELOCITY", LimitKind::VELOCITY)
    .value("REFERENCE_POSITION", LimitKind::REFERENCE_POSITION);
  nb::class_<Failure>(m, "Failure")
    .def_ro("status", &Failure::status)
    .def_ro("joint", &Failure::joint)
    .def_ro("kind", &Failure::kind)
    .def_ro("value", &Failure::value)
    .def_ro("limit", &Failure::limit)
    .def_ro("condition", &Failure::condition);

  // model-io.hpp
  nb::class_<pinocchio::Model>(m, "Model", "A Pinocchio model in the core (from pin.Model.saveToString()).")
    .def_prop_ro("nq", [](const pinocchio::Model & model) { return model.nq; })
    .def_prop_ro("nv", [](const pinocchio::Model & model) { return model.nv; })
    .def_prop_ro("nframes", [](const pinocchio::Model & model) { return model.nframes; })
    .def("frame_id", [](const pinocchio::Model & model, const std::string & name) {
      if (!model.existFrame(name))
        throw nb::key_error(("unknown frame '" + name + "'").c_str());
      return static_cast<int>(model.getFrameId(name));
    });
  m.def("model_from_string", &model_from_string, "text"_a);
  m.def("model_from_file", &model_from_file, "path"_a);

  // task.hpp, frame-task.hpp, com-task.hpp, constraint.hpp
  nb::class_<Task>(m, "Task")
    .def_prop_ro("dim", &Task::dim)
    .def_prop_ro("rows", &Task::rows)
    .def_prop_ro("name", &Task::name)
    .def_prop_ro("has_target", &Task::has_target)
    .def_prop_ro("holds_measured", &Task::holds_measured)
    .def_prop_ro("target", [](const Task & task) { return copy(task.target()); })
    .def_prop_ro("target_velocity", [](const Task & task) { return copy(task.target_velocity()); })
    .def("set_target", &Task::set_target, "x_d"_a, "xdot_d"_a);
  nb::class_<FrameTask, Task>(m, "FrameTask")
    .def(nb::init<const pinocchio::Model &, const std::string &, const std::string &, const std::string &,
                  const Eigen::VectorXd &, const Eigen::VectorXd &>(),
         "model"_a, "frame"_a, "axes"_a = "xyz", "angular_axes"_a = "",
         "gain_p"_a = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_P), "gain_d"_a = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_D))
    .def_prop_ro("frame_id", &FrameTask::frame_id)
    .def_prop_ro("target_rotation", [](const FrameTask & task) { return nb::cast(Eigen::Matrix3d(task.target_rotation())); })
    .def("set_target_placement",
         [](FrameTask & task, const Eigen::Matrix3d & rotation, const Eigen::Vector3d & translation, const Vector & xdot_d) {
           return task.set_target(pinocchio::SE3(rotation, translation), xdot_d);
         },
         "rotation"_a, "translation"_a, "xdot_d"_a);
  nb::class_<ComTask, Task>(m, "ComTask")
    .def(nb::init<const std::string &, const Eigen::VectorXd &, const Eigen::VectorXd &>(), "axes"_a = "xy",
         "gain_p"_a = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_P), "gain_d"_a = Eigen::VectorXd::Constant(1, DEFAULT_GAIN_D));
  nb::class_<Constraint>(m, "Constraint")
    .def(nb::init<std::shared_ptr<Task>>(), "task"_a)
    .def_prop_ro("task", &Constraint::task)
    .def_prop_ro("velocity", [](const Constraint & c) { return copy(c.velocity()); })
    .def("set_velocity", &Constraint::set_velocity, "c"_a);

  nb::class_<Feed>(m, "Feed", "Target and velocity buffers read by Compensator.step_into before each step.")
    .def(nb::init<>())
    .def("add_target",
         [](Feed & feed, std::shared_ptr<Task> task, Buffer x_d, Buffer xdot_d) {
           feed.targets.push_back({std::move(task), x_d, xdot_d});
         },
         "task"_a, "x_d"_a.noconvert(), "xdot_d"_a.noconvert())
    .def("add_placement",
         [](Feed & feed, std::shared_ptr<FrameTask> task, Buffer rows, Rotation rotation, Buffer xdot_d,
            std::vector<int> linear) {
           for (int axis : linear)
             if (axis < 0 || axis > 2)
               throw nb::value_error("linear: position axes are 0, 1 or 2");
           if (rows.shape(0) < linear.size())
             throw nb::value_error("rows: fewer than the position axes");
           feed.placements.push_back({std::move(task), rows, xdot_d, rotation, std::move(linear)});
         },
         "task"_a, "rows"_a.noconvert(), "rotation"_a.noconvert(), "xdot_d"_a.noconvert(), "linear"_a)
    .def("add_velocity",
         [](Feed & feed, std::shared_ptr<Constraint> constraint, Buffer c) {
           feed.velocities.push_back({std::move(constraint), c});
         },
         "constraint"_a, "c"_a.noconvert())
    .def("send", &Feed::send);

  // inverses.hpp, damping.hpp
  nb::class_<Inverse>(m, "Inverse");
  nb::class_<PseudoInverse, Inverse>(m, "PseudoInverse")
    .def(nb::init<double>(), "max_condition"_a = DEFAULT_MAX_CONDITION);
  nb::class_<SRInverse, Inverse>(m, "SRInverse").def(nb::init<double>(), "k"_a = DEFAULT_K);
  nb::class_<ManipulabilityDamping, Inverse>(m, "ManipulabilityDamping").def(nb::init<double, double>(), "w0"_a, "k0"_a);
  nb::class_<SigmaMinDamping, Inverse>(m, "SigmaMinDamping").def(nb::init<double, double>(), "epsilon"_a, "k_max"_a);
  nb::class_<SelectivelyDampedLS, Inverse>(m, "SelectivelyDampedLS")
    .def(nb::init<double, double>(), "T"_a, "gamma_max"_a = M_PI / 4);

  // limits.hpp, limiter.hpp
  nb::enum_<LimitPolicy>(m, "LimitPolicy").value("SCALE", LimitPolicy::SCALE).value("RAISE", LimitPolicy::RAISE);
  nb::class_<JointLimits>(m, "JointLimits")
    .def(nb::init<const pinocchio::Model &, LimitPolicy>(), "model"_a, "policy"_a = LimitPolicy::SCALE)
    .def(nb::init<const Eigen::VectorXd &, const Eigen::VectorXd &, const Eigen::VectorXd &, LimitPolicy>(),
         "lower"_a, "upper"_a, "velocity"_a, "policy"_a = LimitPolicy::SCALE)
    .def_prop_ro("lower", [](const JointLimits & l) { return copy(l.lower()); })
    .def_prop_ro("upper", [](const JointLimits & l) { return copy(l.upper()); })
    .def_prop_ro("velocity", [](const JointLimits & l) { return copy(l.velocity()); });
  nb::enum_<BoundForm>(m, "BoundForm").value("DERIVED", BoundForm::DERIVED).value("PD", BoundForm::PD);
  nb::class_<LyapunovLimiter>(m, "LyapunovLimiter")
    .def(nb::init<const Eigen::VectorXd &, const Eigen::VectorXd &, BoundForm>(), "K_P"_a, "K_D"_a,
         "form"_a = BoundForm::DERIVED);

  // compensator.hpp
  m.attr("MAX_MAGNITUDE") = MAX_MAGNITUDE;
  m.attr("QUATERNION_TOLERANCE") = QUATERNION_TOLERANCE;
  nb::class_<Compensator>(m, "Compensator")
    .def("__init__",
         [](Compensator * self, const pinocchio::Model & model, std::vector<std::shared_ptr<Task>> tasks,
            std::vector<std::shared_ptr<Constraint>> constraints, const Inverse & inverse, const JointLimits & limits,
            std::optional<LyapunovLimiter> limiter, double T, double posture_gain, int support, double max_magnitude,
            double quaternion_tolerance) {
           CompensatorOptions options;
           options.T = T;
           options.posture_gain = posture_gain;
           options.support = support;
           options.max_magnitude = max_magnitude;
           options.quaternion_tolerance = quaternion_tolerance;
           new (self) Compensator(model, std::move(tasks), std::move(constraints), inverse, limits, limiter, options);
         },
         "model"_a, "tasks"_a, "constraints"_a, "inverse"_a, "limits"_a, "limiter"_a.none() = nb::none(),
         "T"_a = DEFAULT_T, "posture_gain"_a = 0.0, "support"_a = -1, "max_magnitude"_a = MAX_MAGNITUDE,
         "quaternion_tolerance"_a = QUATERNION_TOLERANCE, nb::keep_alive<1, 2>())
    .def("step", &Compensator::step, "q_t"_a.noconvert(), "v_t"_a.noconvert(), "q_a"_a.noconvert(), "v_a"_a.noconvert())
    .def("check", &Compensator::check, "q_t"_a.noconvert(), "v_t"_a.noconvert(), "q_a"_a.noconvert(), "v_a"_a.noconvert())
    .def("step_into", &step_into, "q_t"_a.noconvert(), "v_t"_a.noconvert(), "q_a"_a.noconvert(), "v_a"_a.noconvert(),
         "out"_a.noconvert(), "feed"_a.none() = nb::none())
    .def_prop_ro("failure", &Compensator::failure)
    .def_prop_ro("dq", [](const Compensator & c) { return copy(c.dq()); })
    .def_prop_ro("J", [](const Compensator & c) { return nb::cast(Eigen::MatrixXd(c.stack().J())); })
    .def_prop_ro("rhs", [](const Compensator & c) { return copy(c.stack().rhs()); })
    .def_prop_ro("x_err", [](const Compensator & c) { return copy(c.stack().x_err()); })
    .def_prop_ro("q_d", [](const Compensator & c) { return copy(c.correction().q_d); })
    .def_prop_ro("v_d", [](const Compensator & c) { return copy(c.correction().v_d); })
    .def_prop_ro("condition", [](const Compensator & c) { return c.correction().condition; })
    .def_prop_ro("scale", [](const Compensator & c) { return c.correction().scale; })
    .def_prop_ro("targets_ready", [](const Compensator & c) { return c.stack().targets_ready(); })
    .def("reset", nb::overload_cast<>(&Compensator::reset))
    .def("reset", nb::overload_cast<const Vector &>(&Compensator::reset), "dq"_a)
    .def("set_support", &Compensator::set_support, "frame_id"_a);
}
