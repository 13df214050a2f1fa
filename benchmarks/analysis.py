"""Speed of the trajectory analysis (Sec. IV–V): 10 s of Talos walking at 4 ms, five k values.

    python benchmarks/analysis.py

Measures the whole `analyze_trajectory` (Jacobians along the walk with Pinocchio, then the
vectorised σ, κ, Δ, κ(J^*), Γ and the k rule) and, in the same run, a plain per-sample NumPy
baseline computing the same series with np.linalg.pinv, np.linalg.cond and explicit inverses.
"""

from __future__ import annotations

import time

import numpy as np

import jacomp as jc
from jacomp.analysis.jacobians import jacobians_along
from jacomp.analysis.trajectory_analysis import DEFAULT_K_VALUES, analyze_trajectory
from jacomp.trajectory.files import Trajectory
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import generate_gait


def numpy_baseline(J: np.ndarray, k_values) -> None:
    previous = None
    for Ji in J:
        pinv = np.linalg.pinv(Ji)
        np.linalg.svd(pinv, compute_uv=False)
        if previous is not None:
            np.abs(pinv - previous).sum()
        previous = pinv
        for k in k_values:
            sr = Ji.T @ np.linalg.inv(Ji @ Ji.T + k * np.eye(len(Ji)))
            np.linalg.cond(sr)
            np.abs(Ji @ sr - np.eye(len(Ji))).sum()


def main() -> None:
    robot = jc.load_robot("talos")
    walk = generate_gait(
        robot, GaitParameters(steps=8, length=0.1, duration=0.8, double_support=0.2)
    ).trajectory
    n = round(10.0 / walk.T)
    plan = {k: v[:n] for k, v in walk.plan.items()}
    walk = Trajectory(t=walk.t[:n], joint_names=walk.joint_names, q=walk.q[:n], base=walk.base[:n], plan=plan)
    print(f"Talos walk: {len(walk)} samples at {walk.T * 1e3:g} ms ({walk.duration:.1f} s)")
    print(f"k = {DEFAULT_K_VALUES}")
    for task_set in ("com:xy,swing_sole:xyz", "com:xyz,swing_sole:xyz/xyz"):
        times, with_damping = [], []
        for _ in range(3):
            start = time.perf_counter()
            analyze_trajectory(robot, walk, task_sets=[task_set], damping=False)
            times.append(time.perf_counter() - start)
            start = time.perf_counter()
            analyze_trajectory(robot, walk, task_sets=[task_set])
            with_damping.append(time.perf_counter() - start)
        start = time.perf_counter()
        J = jacobians_along(robot, walk, task_set)
        jacobians = time.perf_counter() - start
        start = time.perf_counter()
        numpy_baseline(J, DEFAULT_K_VALUES)
        baseline = time.perf_counter() - start
        whole = min(times)
        print(
            f"  {task_set:<28} m = {J.shape[1]:>2}: analysis {whole:.2f} s (Jacobians {jacobians:.2f} s), "
            f"{min(with_damping):.2f} s with the damping-policy comparison; per-sample NumPy baseline "
            f"of the series {baseline:.2f} s -> {baseline / (whole - jacobians):.0f}x"
        )


if __name__ == "__main__":
    main()
