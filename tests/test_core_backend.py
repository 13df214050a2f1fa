"""The C++ core (``backend="core"``) against the Python path, the reference: same results to 1e-12
on every built-in robot and task set, floating base included, and the same errors."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import jacomp as jc
from jacomp.damping import ManipulabilityDamping, SelectivelyDampedLS, SigmaMinDamping
from jacomp.limiter import LyapunovLimiter
from jacomp.limits import JointLimits

pytest.importorskip("jacomp_core", reason="the C++ core is not installed (pip install ./cpp)")

TOLERANCE = 1e-12
CONDITION_TOLERANCE = 1e-10
"""Relative, for the condition estimate: both run dpocon's iterations, on factors that differ in
the last bits (measured: up to 8e-13), and it is a diagnostic, not a command."""
ROBOTS = jc.builtin_robots()


def task_sets(robot: jc.Robot) -> dict[str, tuple[list, list, str | None]]:
    """Task sets (tasks, constraints, support) for ``robot``: one built afresh per backend."""
    if not robot.floating_base:
        frames = [f for f in ("foot", "hip") if robot.model.existFrame(f)]
        return {
            "foot xy": ([jc.FrameTask(robot, frames[0], axes="xy")], [], None),
            "hip xy, foot held in y": (
                [jc.FrameTask(robot, frames[1], axes="xy")],
                [jc.Constraint(jc.FrameTask(robot, frames[0], axes="y"))],
                None,
            ),
            "foot x and rotation z": ([jc.FrameTask(robot, frames[0], axes="x", angular_axes="z")], [], None),
        }
    left, right = robot.frame("left_sole"), robot.frame("right_sole")
    return {
        "CoM xyz + right sole xyz": (
            [jc.ComTask(robot, axes="xyz"), jc.FrameTask(robot, right, axes="xyz")],
            [],
            left,
        ),
        "CoM xy, right sole held (6-D)": (
            [jc.ComTask(robot, axes="xy")],
            [jc.Constraint(jc.FrameTask(robot, right, axes="xyz", angular_axes="xyz"))],
            left,
        ),
        "right sole pose + torso rotation": (
            [
                jc.FrameTask(robot, right, axes="xyz", angular_axes="xyz"),
                jc.FrameTask(robot, robot.frame("torso"), axes="", angular_axes="xy"),
            ],
            [],
            left,
        ),
        SWITCHING: (
            [
                jc.ComTask(robot, axes="xyz"),
                jc.FrameTask(robot, robot.frame("torso"), axes="", angular_axes="xyz"),
            ],
            [],
            left,
        ),
    }


SWITCHING = "CoM xyz + torso rotation, support switched"
"""The task set whose support switches between the soles: no task on a sole, whose rows vanish
while it is the support (rows of rounding noise, which J^* amplifies by 1/k)."""


def _options(robot: jc.Robot, variant: str) -> dict:
    n = robot.n_joints
    return {
        "sr": {},
        "pseudo": {"inverse": jc.PseudoInverse()},
        "manipulability": {"inverse": ManipulabilityDamping(w0=10.0, k0=1e-3)},
        "sigma-min": {"inverse": SigmaMinDamping(epsilon=10.0, k_max=1e-3)},
        "sdls": {"inverse": SelectivelyDampedLS(T=jc.DEFAULT_T)},
        "posture + limiter": {
            "posture_gain": 0.5,
            "limiter": LyapunovLimiter(K_P=np.full(n, 3000.0), K_D=30.0),
        },
        "tight limits": {"limits": _tight_limits(robot)},
    }[variant]


def _tight_limits(robot: jc.Robot) -> JointLimits:
    limits = JointLimits(robot)
    q0 = robot.joints(robot.q0)
    limits.lower[:] = np.minimum(limits.lower, q0 - 0.02)
    limits.upper[:] = np.maximum(limits.upper, q0 + 0.02)
    limits.lower[::2], limits.upper[::2] = q0[::2] - 2e-4, q0[::2] + 2e-4  # half the joints at a stop
    limits.velocity[:] = 0.5
    return limits


VARIANTS = ("sr", "pseudo", "manipulability", "sigma-min", "sdls", "posture + limiter", "tight limits")


def _pair(robot: jc.Robot, name: str, variant: str) -> tuple[jc.Compensator, jc.Compensator]:
    pair = []
    for backend in ("python", "core"):
        tasks, constraints, support = task_sets(robot)[name]
        pair.append(
            jc.Compensator(
                robot, tasks, constraints, support=support, backend=backend, **_options(robot, variant)
            )
        )
    return pair[0], pair[1]


def _run(comp: jc.Compensator, robot: jc.Robot, seed: int, *, switch: bool) -> list[jc.Correction]:
    """A loop of 25 samples: noisy measurements, a target set midway, a support switch there and
    back (``switch``), a reset, the stack read before it (on the core, a read recomputes it)."""
    rng = np.random.default_rng(seed)
    q_t = robot.joints(robot.q0)
    n = robot.n_joints
    corrections = []
    q_a = robot.q0.copy()
    for k in range(25):
        q_a[robot.idx_q] = q_t + comp.dq + 0.01 * rng.standard_normal(n)
        v_a = 0.05 * rng.standard_normal(robot.nv)
        v_t = 0.01 * rng.standard_normal(n)
        if k == 10:
            task = comp.tasks[0]
            if isinstance(task, jc.FrameTask) and task.has_orientation:
                placement = robot.frame_placement(q_a, task.frame)
                task.set_target(pin.SE3(placement.rotation, placement.translation + 0.01))
            else:
                task.set_target(task.target + 0.005, np.full(task.dim, 0.01))
        if k == 12 and comp.constraints:
            comp.constraints[0].set_velocity(np.full(comp.constraints[0].dim, 1e-3))
        if k in (15, 17) and switch:
            comp.set_support(robot.frame("right_sole" if k == 15 else "left_sole"))
        if k == 20:
            assert comp.stack.targets_ready  # a read of the stack before a reset does not change it
            comp.reset(dq=comp.dq * 0.5)
        corrections.append(comp.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a))
    return corrections


def _robot(name: str) -> jc.Robot:
    return jc.load_robot(name)


@pytest.mark.parametrize("robot_name", ROBOTS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_backends_agree(robot_name: str, variant: str) -> None:
    robot = _robot(robot_name)
    for name in task_sets(robot):
        python, core = _pair(robot, name, variant)
        switch = name == SWITCHING
        runs = zip(_run(python, robot, 1, switch=switch), _run(core, robot, 1, switch=switch))
        for k, (a, b) in enumerate(runs):
            where = f"{robot_name}, {name}, {variant}, sample {k}"
            for field in ("q_d", "v_d", "dq", "v_c", "x_err"):
                np.testing.assert_allclose(
                    getattr(b, field), getattr(a, field), rtol=0, atol=TOLERANCE, err_msg=f"{where}: {field}"
                )
            assert abs(b.scale - a.scale) <= TOLERANCE, f"{where}: scale"
            # ‖q̇_c‖ agrees as q̇_c does, within sqrt(n) times its elements' tolerance
            assert b.v_c_norm == pytest.approx(np.linalg.norm(b.v_c), rel=1e-14, abs=1e-300), where
            assert b.condition == pytest.approx(a.condition, rel=CONDITION_TOLERANCE), f"{where}: condition"
        np.testing.assert_allclose(core.dq, python.dq, rtol=0, atol=TOLERANCE)
        for field in ("J", "rhs", "x_err"):  # the stack after a core step: that of its q_a, v_a
            np.testing.assert_allclose(
                getattr(core.stack, field), getattr(python.stack, field), rtol=0, atol=TOLERANCE
            )
        np.testing.assert_allclose(core.state.q, python.state.q, rtol=0, atol=TOLERANCE)
        np.testing.assert_allclose(core.singular_values(), python.singular_values(), rtol=0, atol=1e-10)
        assert core.tasks[0].target == pytest.approx(python.tasks[0].target, abs=TOLERANCE)


def _failure(comp: jc.Compensator, **inputs) -> tuple[type, str, np.ndarray]:
    dq = comp.dq
    with pytest.raises(jc.JacompError) as info:
        comp.step(**inputs)
    np.testing.assert_array_equal(comp.dq, dq)  # nothing changed
    return type(info.value), str(info.value), dq


def test_backends_fail_alike() -> None:
    robot = _robot("scara4")
    q_t, zero = robot.joints(robot.q0), np.zeros(robot.n_joints)
    q_a = robot.q0 + 0.01
    cases = {
        "NaN": {"q_t": q_t, "v_t": zero, "q_a": np.where(np.arange(robot.nq) == 1, np.nan, q_a), "v_a": zero},
        "shape": {"q_t": q_t[:2], "v_t": zero, "q_a": q_a, "v_a": zero},
        "complex": {"q_t": q_t + 0j, "v_t": zero, "q_a": q_a, "v_a": zero},
        "beyond a limit": {"q_t": q_t + 10.0, "v_t": zero, "q_a": q_a, "v_a": zero},
        "list inputs, fine": None,
    }
    for variant_limits in ("scale", "raise"):
        results = []
        for backend in ("python", "core"):
            foot = jc.FrameTask(robot, "foot", axes="xy")
            limits = JointLimits(robot, policy=variant_limits)
            limits.velocity[:] = 1e-9 if variant_limits == "raise" else limits.velocity
            comp = jc.Compensator(robot, [foot], limits=limits, backend=backend)
            outcome = []
            for inputs in cases.values():
                if inputs is None:
                    if variant_limits == "raise":
                        foot.set_target([1.5, 0.2])
                        outcome.append(
                            _failure(comp, q_t=list(q_t), v_t=list(zero), q_a=list(q_a), v_a=list(zero))[:2]
                        )
                    else:
                        outcome.append(
                            comp.step(q_t=list(q_t), v_t=list(zero), q_a=list(q_a), v_a=list(zero)).q_d
                        )
                    continue
                outcome.append(_failure(comp, **inputs)[:2])
                assert foot.target is None  # a failed first step captures nothing
            results.append(outcome)
        for a, b in zip(*results):
            if isinstance(a, np.ndarray):
                np.testing.assert_allclose(b, a, rtol=0, atol=TOLERANCE)
            else:
                assert b == a


def test_singular_jacobian_alike() -> None:
    robot = _robot("scara4")
    q = robot.q0.copy()
    q[robot.idx_q] = 0.0  # stretched: the foot's Jacobian loses rank
    messages = []
    for backend in ("python", "core"):
        comp = jc.Compensator(
            robot, [jc.FrameTask(robot, "foot", axes="xy")], inverse=jc.PseudoInverse(), backend=backend
        )
        with pytest.raises(jc.SingularJacobian) as info:
            comp.step(q_t=robot.joints(q), v_t=np.zeros(robot.n_joints), q_a=q, v_a=np.zeros(robot.nv))
        messages.append(info.value.limit)
    assert messages[0] == messages[1]


def test_core_refuses_what_it_cannot_compute() -> None:
    robot = _robot("scara4")

    class Custom(jc.SRInverse):
        pass

    with pytest.raises(jc.InvalidParameter, match="no equivalent"):
        jc.Compensator(robot, [jc.FrameTask(robot, "foot", axes="xy")], inverse=Custom(), backend="core")
    # by default, the core where it computes the problem and the reference where it does not
    task = jc.FrameTask(robot, "foot", axes="xy")
    assert jc.Compensator(robot, [task]).backend == "core"
    assert jc.Compensator(robot, [task], inverse=Custom()).backend == "python"
    with pytest.raises(jc.InvalidParameter, match="backend must be"):
        jc.Compensator(robot, [jc.FrameTask(robot, "foot", axes="xy")], backend="fortran")


WALK_TOLERANCE = 1e-9
"""q_d of two closed-loop walks, rad: each step agrees to 1e-12, and the plant, the estimator and
the feedback laws run on what the steps commanded (measured: at most 2.2e-16 on biped17)."""


@pytest.mark.slow
@pytest.mark.parametrize("attitude_gain", [0.0, 2.0])
def test_a_compensated_walk_is_the_same_on_both_backends(attitude_gain: float) -> None:
    """With the body attitude task too (a rotation-only FrameTask whose target is set each sample)."""
    from jacomp.sim import JointPD
    from jacomp.sim.playback import play
    from jacomp.trajectory.footsteps import GaitParameters
    from jacomp.trajectory.gait import generate_gait
    from jacomp.walking import FeedbackGains, WalkingCompensator

    robot = _robot("biped17")
    trajectory = generate_gait(robot, GaitParameters(steps=3, length=0.06)).trajectory
    gains = FeedbackGains.for_robot(robot, attitude_gain=attitude_gain)
    logs = []
    for backend in ("python", "core"):
        walker = WalkingCompensator(robot, trajectory, feedback="zmp", gains=gains, backend=backend)
        assert {c.backend for c in walker._compensators} == {backend}
        result = play(robot, trajectory, JointPD(robot), walker=walker)
        assert not result.fell and result.simulated == pytest.approx(len(trajectory) * trajectory.T)
        logs.append(result.log)
    python, core = logs
    q_t = trajectory.q[: len(python.t)]
    assert np.abs(python.q_d - q_t).max() > 1e-3  # the walk is compensated: Δq is not zero
    np.testing.assert_allclose(core.q_d, python.q_d, rtol=0, atol=WALK_TOLERANCE)
    np.testing.assert_allclose(core.v_d, python.v_d, rtol=0, atol=WALK_TOLERANCE)


def _bad(robot: jc.Robot, name: str, index: int, value: complex) -> dict[str, np.ndarray]:
    """Valid inputs at rest with ``name`` [index] set to ``value``."""
    inputs = {
        "q_t": robot.joints(robot.q0),
        "v_t": np.zeros(robot.n_joints),
        "q_a": robot.q0.copy(),
        "v_a": np.zeros(robot.nv),
    }
    array = inputs[name].astype(complex) if isinstance(value, complex) else inputs[name]
    array[index] = value
    inputs[name] = array
    return inputs


BAD_INPUTS = {  # robot, (input, index, value) or a callable on the inputs
    "NaN in q_a": ("scara4", ("q_a", 1, np.nan)),
    "Inf in v_t": ("scara4", ("v_t", 0, -np.inf)),
    "complex v_a": ("scara4", ("v_a", 0, 1j)),
    "q_a beyond the magnitude bound": ("scara4", ("q_a", 2, 2e6)),
    "v_a beyond it": ("scara4", ("v_a", 0, -1e300)),
    "q_t beyond a limit and the bound": ("scara4", ("q_t", 0, 1e7)),
    "q_t beyond a limit": ("scara4", ("q_t", 0, 10.0)),
    "NaN in the base quaternion": ("biped17", ("q_a", 4, np.nan)),
    "base position beyond the bound": ("biped17", ("q_a", 0, 1e9)),
    "zero base quaternion": ("biped17", lambda q: q.__setitem__(slice(3, 7), 0.0)),
    "unnormalised base quaternion": ("biped17", lambda q: q.__setitem__(slice(3, 7), [0.0, 0.0, 0.0, 2.0])),
    "a quaternion beyond the tolerance": ("biped17", lambda q: q.__setitem__(6, 1.0 + 2e-3)),
    "strings for v_t": ("scara4", {"v_t": ["a"] * 4}),
}


@pytest.mark.parametrize("case", BAD_INPUTS)
def test_both_backends_refuse_the_same_inputs_alike(case: str) -> None:
    """The issue-9 checks (finite, magnitude, base quaternion, reference limits) on the core path:
    the same class, the same message, Δq and the captured targets unchanged."""
    robot_name, change = BAD_INPUTS[case]
    robot = _robot(robot_name)
    if isinstance(change, dict):  # whole inputs replaced
        inputs = _bad(robot, "q_a", 0, robot.q0[0])
        inputs.update(change)
    elif callable(change):
        inputs = _bad(robot, "q_a", 0, robot.q0[0])
        change(inputs["q_a"])
    else:
        inputs = _bad(robot, *change)
    outcomes = []
    for backend in ("python", "core"):
        if robot.floating_base:
            tasks, _, support = task_sets(robot)["CoM xyz + right sole xyz"]
        else:
            tasks, support = [jc.FrameTask(robot, "foot", axes="xy")], None
        comp = jc.Compensator(robot, tasks, support=support, backend=backend)
        error_class, message, _ = _failure(comp, **inputs)
        assert all(task.target is None for task in tasks)  # the failed first step captured nothing
        outcomes.append((error_class, message))
    assert outcomes[1] == outcomes[0]
    assert outcomes[0][0] is not jc.JacompError  # a specific class


def test_the_core_bounds_are_the_python_paths() -> None:
    import jacomp_core

    from jacomp._validation import MAX_MAGNITUDE
    from jacomp.compensator import QUATERNION_TOLERANCE

    assert jacomp_core.MAX_MAGNITUDE == MAX_MAGNITUDE == 1e6
    assert jacomp_core.QUATERNION_TOLERANCE == QUATERNION_TOLERANCE == 1e-3


def test_the_installed_core_ships_its_type_stubs(tmp_path: Path) -> None:
    """The stubs that mypy reads for `jacomp._core_backend`, generated at build time
    (nanobind_add_stub in cpp/CMakeLists.txt): installed with py.typed, what stubgen makes from
    the installed module with the source tree's patterns, every name typed (no `object`)."""
    import jacomp_core

    pytest.importorskip("nanobind", reason="the stub generator comes with nanobind, the core's build")
    package = Path(jacomp_core.__file__).parent
    assert (package / "py.typed").is_file()
    installed = (package / "_core.pyi").read_text()
    patterns = Path(__file__).parents[1] / "cpp" / "bindings" / "jacomp_core.stubgen-patterns"
    command = [sys.executable, "-m", "nanobind.stubgen", "-q", "-m", "jacomp_core._core"]
    subprocess.run([*command, "-p", str(patterns), "-o", str(tmp_path / "_core.pyi")], check=True)
    assert (tmp_path / "_core.pyi").read_text() == installed, "stale: reinstall the core (pip install ./cpp)"
    assert re.search(r"\bobject\b", installed) is None
    for name in set(jacomp_core.__all__) & set(dir(jacomp_core._core)):
        assert re.search(rf"^(class {name}\b|def {name}\(|{name}: )", installed, re.MULTILINE), name


def test_the_cores_corrections_are_copies() -> None:
    """Each correction owns its arrays: a later step, or writing to one of them, changes no other."""
    scara = jc.load_robot("scara4")
    compensator = jc.Compensator(scara, [jc.FrameTask(scara, "foot", axes="xy")], backend="core")
    q, v = scara.q0.copy(), np.zeros(scara.nv)
    first = compensator.step(q_t=q, v_t=v, q_a=q + 0.1, v_a=v)
    kept = [np.array(x) for x in first[:5]]
    second = compensator.step(q_t=q, v_t=v, q_a=q + 0.2, v_a=v)
    for before, now, later in zip(kept, first[:5], second[:5]):
        np.testing.assert_array_equal(now, before)
        assert not np.shares_memory(now, later)
    assert not np.array_equal(first.dq, second.dq)
    first.dq[:] = 1e3
    np.testing.assert_array_equal(compensator.dq, second.dq)
    assert first.q_d.shape == first.dq.shape == (scara.n_joints,) and first.x_err.shape == (2,)


def test_the_core_reads_targets_from_the_tasks_buffers() -> None:
    """Targets and constraint velocities reach the core through the buffers that the Python tasks
    write in place (a ``jacomp_core.Feed``): after a step the core's tasks hold what the Python
    tasks were last given, a rotation target included."""
    import jacomp_core

    talos = jc.load_robot("talos")
    com = jc.ComTask(talos, axes="xy")
    torso = jc.FrameTask(talos, talos.frame("torso"), axes="", angular_axes="xy")
    right = jc.Constraint(jc.FrameTask(talos, talos.frame("right_sole"), axes="xyz", angular_axes="xyz"))
    comp = jc.Compensator(talos, [com, torso], [right], support=talos.frame("left_sole"), backend="core")
    inputs = {
        "q_t": talos.joints(talos.q0),
        "v_t": np.zeros(talos.n_joints),
        "q_a": talos.q0,
        "v_a": np.zeros(talos.nv),
    }
    comp.step(**inputs)
    rotation = pin.rpy.rpyToMatrix(0.02, -0.03, 0.1)
    torso.set_target(pin.SE3(rotation, np.zeros(3)), [0.1, 0.2])
    com.set_target([0.01, -0.02], [0.3, 0.4])
    right.set_velocity(np.arange(6) * 1e-3)
    comp.step(**inputs)
    (_, core_com), (_, core_torso) = comp._core._tasks
    ((_, core_right),) = comp._core._constraints
    np.testing.assert_array_equal(core_torso.target_rotation, rotation)
    np.testing.assert_array_equal(core_torso.target_velocity, [0.1, 0.2])
    np.testing.assert_array_equal(core_com.target, [0.01, -0.02])
    np.testing.assert_array_equal(core_com.target_velocity, [0.3, 0.4])
    np.testing.assert_array_equal(core_right.velocity, np.arange(6) * 1e-3)
    held = torso.target_rotation  # a copy: the task's own buffer is the one the core reads
    held[...] = 0.0
    np.testing.assert_array_equal(torso.target_rotation, rotation)
    with pytest.raises(ValueError, match="position axes"):
        jacomp_core.Feed().add_placement(core_torso, np.zeros(2), np.eye(3), np.zeros(2), [3])
