"""Cost of one compensator step (µs, median of many runs): the Python path, the C++ core called
from Python, and the core called from C++, in one run.

    python benchmarks/step.py [--runs N]

Cases: scara4 with the foot task (x, y); Talos (32 joints, free-flyer) with CoM (x, y, z) and
the right-sole position (x, y, z) while the left sole is the support (6-D, eliminated from the
base: the 12 rows of issue 10, 6 of them the support's), and with CoM (x, y) while the right sole
is held in 6-D (double support). Bars of issue 10: the Talos CoM + sole case within 4.3 µs from
C++ and 8 µs from Python, scara4 within 1 µs from C++. The Pinocchio floor is the kinematics
alone (joint Jacobians, frame placements, CoM Jacobian), from Python.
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

BARS = {"scara4": {"C++": 1.0}, "talos CoM": {"C++": 4.3, "core (Py)": 8.0}}
"""Issue 10's bars, µs."""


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
            "",
            talos,
            talos_double,
            ["support left_sole_link", "com xy", "constraint right_sole_link xyz xyz"],
        ),
    }


def cpp_step_us(robot: jc.Robot, lines: list[str], q_t: np.ndarray, q_a: np.ndarray, runs: int) -> float:
    """The C++ benchmark (jacomp_bench_step) on the same problem, µs per step."""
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
    return float(output.split("step_us")[1].split()[0])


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
    columns = ("python", "core (Py)", "C++")
    print(f"{'case':<66} {'rows':>4} " + " ".join(f"{c:>9}" for c in columns) + f" {'kinem.':>7}  bars")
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
            times["core (Py)"] = median_us(lambda: core.step(q_t=q_t, v_t=v_t, q_a=q_a, v_a=v_a), args.runs)  # noqa: B023
            times["C++"] = cpp_step_us(robot, lines, q_t, q_a, args.runs)
        cells = " ".join(f"{times[c]:9.2f}" if c in times else f"{'-':>9}" for c in columns)
        bars = ", ".join(
            f"{c} {times[c]:.2f}/{bar:.1f} = {times[c] / bar:.2f}"
            for c, bar in BARS.get(bar_key, {}).items()
            if c in times
        )
        print(f"{name:<66} {comp.stack.m:>4} {cells} {kinematics:7.2f}  {bars}")
    print("python: the Python path (the reference); core (Py): backend='core', the C++ core behind the same")
    print(
        "Python API; C++: the core called from C++ (jacomp_bench_step); kinem.: Pinocchio's kinematics from"
    )
    print("Python; bars: measured/bar of issue 10 (<= 1 meets it).")


if __name__ == "__main__":
    main()
