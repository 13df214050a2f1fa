"""Cost of one compensator step (µs, median of many runs): the Python path, the C++ core called
from Python, and the core called from C++, in one run, against the floor measured in the same
C++ process.

    python benchmarks/step.py [--runs N]

Cases: scara4 with the foot task (x, y); Talos (32 joints, free-flyer) with CoM (x, y, z) and
the right-sole position (x, y, z) while the left sole is the support (6-D, eliminated from the
base: the 12 rows of issue 10, 6 of them the support's), and with CoM (x, y) while the right sole
is held in 6-D (double support). The floor (jacomp_bench_step) is issue 10's: the same rows
stacked whole and solved with Pinocchio and Eigen alone (kinematics, J J^T + k I by a
preallocated LLT, integration), without the compensator's checks, condition estimate and limits.
Issue 10's bars are absolute times measured against a floor of 3.5 µs on its machine: the Talos
CoM + sole case within 4.3 µs from C++ (1.23 floors) and 8 µs from Python (2.29 floors), scara4
within 1 µs from C++. They are judged here in floors of the same run, so that a slower or shared
machine does not move them. Kinem.: Pinocchio's kinematics alone, from Python. Pink: the
baseline issue 10 names, Pink's ``solve_ik`` on the same tasks in this process (the Talos cases;
``pip install -e '.[bench]'``, which ``make bench`` does).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import jacomp as jc

try:
    import jacomp_core
except ImportError:  # the pure-Python install: the Python path only
    jacomp_core = None

ISSUE_FLOOR = 3.5
"""The floor of the Talos CoM + sole case on issue 10's machine, µs: its bars' unit."""
BARS = {"scara4": {"C++": 1.0}, "talos CoM": {"C++": 4.3, "core (Py)": 8.0}}
"""Issue 10's bars, µs on its machine (ISSUE_FLOOR)."""


def median_us(fn: Callable[[], object], runs: int, batch: int = 50) -> float:
    """Median over batches of the mean CPU time per call of this thread, in µs (CPU time: the
    machine is shared, and a preempted batch would count another process's time)."""
    for _ in range(batch):
        fn()
    samples = []
    for _ in range(max(1, runs // batch)):
        start = time.thread_time_ns()
        for _ in range(batch):
            fn()
        samples.append((time.thread_time_ns() - start) / batch / 1e3)
    return statistics.median(samples)


PINK_CASES = {
    "talos CoM": ("xyz", "frame"),
    "talos double": ("xy", "constraint"),
}
"""Pink's equivalent of a case: the CoM axes, and the right sole as a position task or a 6-D
constraint; the left sole is a 6-D constraint (the support), as in the compensator."""


def pink_step_us(robot: jc.Robot, key: str, q_a: np.ndarray, runs: int) -> float | None:
    """Pink's ``solve_ik`` (quadprog, its default configuration and velocity limits) on the same
    problem, kinematics update included, µs; None without Pink (pip install pin-pink
    "qpsolvers[quadprog]") or for a case without an equivalent."""
    try:
        import pink
        from pink.tasks import ComTask, FrameTask
    except ImportError:
        return None
    if key not in PINK_CASES:
        return None
    axes, right_as = PINK_CASES[key]
    model = robot.model
    q = q_a.copy()  # Pink refuses a configuration beyond the joint limits
    q[robot.idx_q] = np.clip(
        q[robot.idx_q], model.lowerPositionLimit[robot.idx_q], model.upperPositionLimit[robot.idx_q]
    )
    configuration = pink.Configuration(model, model.createData(), q)
    left = FrameTask(robot.frame("left_sole"), position_cost=1.0, orientation_cost=1.0)
    right = FrameTask(
        robot.frame("right_sole"), position_cost=1.0, orientation_cost=0.0 if right_as == "frame" else 1.0
    )
    com = ComTask(cost=[1.0 if a in axes else 0.0 for a in "xyz"])
    tasks, constraints = ([com, right], [left]) if right_as == "frame" else ([com], [left, right])
    for task in (*tasks, *constraints):
        task.set_target_from_configuration(configuration)

    def step() -> np.ndarray:
        configuration.update(q)
        return pink.solve_ik(configuration, tasks, jc.DEFAULT_T, solver="quadprog", constraints=constraints)

    return median_us(step, runs)


def cases() -> dict[str, tuple[str, jc.Robot, Callable[[str], jc.Compensator], list[str]]]:
    """name -> (bar key, robot, compensator for a backend, the same tasks for the C++ benchmark)."""
    scara = jc.load_robot("scara4")
    talos = jc.load_robot("talos")

    def scara_case(backend: str) -> jc.Compensator:
        return jc.Compensator(scara, [jc.FrameTask(scara, "foot", axes="xy")], backend=backend)

    def talos_com(backend: str) -> jc.Compensator:
        tasks = [jc.ComTask(talos, axes="xyz"), jc.FrameTask(talos, "right_sole_link", axes="xyz")]
        return jc.Compensator(talos, tasks, support="left_sole_link", backend=backend)

    def talos_double(backend: str) -> jc.Compensator:
        right = jc.Constraint(jc.FrameTask(talos, "right_sole_link", axes="xyz", angular_axes="xyz"))
        return jc.Compensator(
            talos, [jc.ComTask(talos, axes="xy")], [right], support="left_sole_link", backend=backend
        )

    return {
        "scara4: foot (x, y)": ("scara4", scara, scara_case, ["frame foot xy"]),
        "talos: CoM (x, y, z) + right sole (x, y, z), left sole support": (
            "talos CoM",
            talos,
            talos_com,
            ["support left_sole_link", "com xyz", "frame right_sole_link xyz"],
        ),
        "talos: CoM (x, y), right sole held (6-D), left sole support": (
            "talos double",
            talos,
            talos_double,
            ["support left_sole_link", "com xy", "constraint right_sole_link xyz xyz"],
        ),
    }


def cpp_step_us(
    robot: jc.Robot, lines: list[str], q_t: np.ndarray, q_a: np.ndarray, runs: int
) -> tuple[float, float]:
    """The C++ benchmark (jacomp_bench_step) on the same problem: the core's step and the floor,
    µs per step."""
    with tempfile.TemporaryDirectory() as folder:
        model, case = Path(folder) / "model.txt", Path(folder) / "case.txt"
        robot.model.saveToText(str(model))
        values = {"q_t": q_t, "q_a": q_a}
        text = [
            f"model {model}",
            *lines,
            *(f"{k} {' '.join(map(repr, v.tolist()))}" for k, v in values.items()),
        ]
        case.write_text("\n".join([*text, f"runs {runs}", ""]))
        output = subprocess.run(
            [str(jacomp_core.bin_dir() / "jacomp_bench_step"), str(case)],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    lines = (line.split() for line in output.splitlines())
    figures = {key: float(value) for key, value, *_ in lines if key.endswith("_us")}  # step_us, floor_us
    return figures["step_us"], figures["floor_us"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--runs", type=int, default=20000, help="calls per measurement (default: %(default)s)"
    )
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"jacomp {jc.__version__}: one compensator step, median of {args.runs} calls, µs of CPU time")
    if jacomp_core is None:
        print("(jacomp_core is not installed: the Python path only; pip install --no-build-isolation ./cpp)")
    columns = ("python", "core (Py)", "C++", "floor", "Pink")
    print(f"{'case':<66} {'rows':>4} " + " ".join(f"{c:>9}" for c in columns) + f" {'kinem.':>7}  bars")
    talos_floor, rows = None, []
    for name, (bar_key, robot, make, lines) in cases().items():
        q_a = robot.q0.copy()
        q_a[robot.idx_q] += 0.05 * rng.standard_normal(robot.n_joints)
        v_a = np.zeros(robot.nv)
        q_t, v_t = robot.joints(robot.q0), np.zeros(robot.n_joints)
        times = {}
        comp = make("python")
        comp.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a)
        times["python"] = median_us(lambda: comp.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a), args.runs)  # noqa: B023
        kinematics = median_us(lambda: comp.stack.kinematics(q_a), args.runs)  # noqa: B023
        if jacomp_core is not None:
            core = make("core")
            core.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a)
            # the C++ runs bracket the one from Python: a shared machine's speed drifts over minutes
            before = cpp_step_us(robot, lines, q_t, q_a, args.runs // 2)
            times["core (Py)"] = median_us(lambda: core.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a), args.runs)  # noqa: B023
            after = cpp_step_us(robot, lines, q_t, q_a, args.runs // 2)
            times["C++"], times["floor"] = ((a + b) / 2 for a, b in zip(before, after))
            if bar_key == "talos CoM":
                talos_floor = times["floor"]
        pink = pink_step_us(robot, bar_key, q_a, args.runs // 10)  # milliseconds a call: fewer calls
        if pink is not None:
            times["Pink"] = pink
        rows.append((name, bar_key, comp.stack.m, times, kinematics))
    for name, bar_key, m, times, kinematics in rows:  # the bars in the Talos floor: all measured first
        cells = " ".join(f"{times[c]:9.2f}" if c in times else f"{'-':>9}" for c in columns)
        print(f"{name:<66} {m:>4} {cells} {kinematics:7.2f}  {bars(bar_key, times, talos_floor)}")
    print("python: the Python path (the reference); core (Py): backend='core', the C++ core behind the")
    print("same Python API; C++: the core called from C++; floor: the same rows with Pinocchio and Eigen")
    print("alone, in the C++ process; kinem.: Pinocchio's kinematics from Python. Bars: issue 10's in")
    print(
        f"floors of the Talos case (its {ISSUE_FLOOR} µs), measured/bar (<= 1 meets it). Pink: its solve_ik"
    )
    print(
        "(quadprog) on the same tasks, the left sole a constraint, kinematics included ('-': not installed,"
    )
    print('pip install pin-pink "qpsolvers[quadprog]").')
    for name, _, _, times, _ in rows:
        if "Pink" in times:
            ratios = ", ".join(
                f"{c} {times['Pink'] / times[c]:.1f}x" for c in ("python", "core (Py)", "C++") if c in times
            )
            print(f"Pink / jacomp, {name.split(':')[1].strip()}: {ratios}")


def bars(key: str, times: dict[str, float], floor: float | None) -> str:
    """Issue 10's bars of one case, in Talos floors of this run: measured / bar."""
    if floor is None:
        return ""
    verdicts = []
    for c, bar in BARS.get(key, {}).items():
        if c in times:
            measured, allowed = times[c] / floor, bar / ISSUE_FLOOR
            verdicts.append(f"{c} {measured:.2f}/{allowed:.2f} floors = {measured / allowed:.2f}")
    return ", ".join(verdicts)


if __name__ == "__main__":
    main()
