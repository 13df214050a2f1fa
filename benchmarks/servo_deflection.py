"""Probe for a next step: replays with the position servos' expected deflection fed forward.

    python benchmarks/servo_deflection.py

A position servo holds its joint at q_d − τ/K_P under a load τ. Here the joint torques τ of the
planned motion come from inverse dynamics (RNEA) with the ground wrench on the stance sole, or
split between the soles in double support in proportion to where the planned ZMP lies between
them, plus the drives' armature; the replay then commands q_t + τ/K_P. Same walks, perturbed
plants and columns as benchmarks/dynamics_filter.py, each walk without ("--") and with ("ff")
the feed-forward, before and after the dynamics filter.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pinocchio as pin
from dynamics_filter import SEEDS, WALKS, header, perturbation, replays, row
from numpy.typing import NDArray

import jacomp as jc
from jacomp.trajectory.dynamics_filter import DEFAULT_ITERATIONS
from jacomp.trajectory.files import Trajectory
from jacomp.trajectory.footsteps import SIDES
from jacomp.trajectory.gait import generate_gait


def derivatives(robot: jc.Robot, q: NDArray[np.float64], T: float) -> tuple[NDArray, NDArray]:
    """v, a (N, nv) by central differences on the configuration manifold (as `multibody_zmp`)."""
    steps = np.array([pin.difference(robot.model, q[k], q[k + 1]) for k in range(len(q) - 1)]) / T
    v, a = np.zeros((len(q), robot.nv)), np.zeros((len(q), robot.nv))
    v[1:-1], v[0], v[-1] = 0.5 * (steps[:-1] + steps[1:]), steps[0], steps[-1]
    a[1:-1] = (steps[1:] - steps[:-1]) / T
    return v, a


def joint_torques(robot: jc.Robot, trajectory: Trajectory) -> NDArray[np.float64]:
    """τ (N, n) of the planned motion with the ground wrench on the planned contacts."""
    plan, q = trajectory.plan, trajectory.configurations(robot)
    v, a = derivatives(robot, q, trajectory.T)
    model, data = robot.model, robot.model.createData()
    soles = {side: robot.frame_id(robot.frame(f"{side}_sole")) for side in SIDES}
    armature = robot.control.armature if robot.control else 0.0
    tau = np.empty((len(q), robot.n_joints))
    for k in range(len(q)):
        full = pin.rnea(model, data, q[k], v[k], a[k]).copy()
        pin.computeJointJacobians(model, data, q[k])
        pin.updateFramePlacements(model, data)
        J = {side: pin.getFrameJacobian(model, data, soles[side], pin.LOCAL) for side in SIDES}
        on = [side for side in SIDES if plan[f"plan_{side}_contact"][k] > 0.5]
        if len(on) == 1:
            wrenches = {on[0]: np.linalg.solve(J[on[0]][:, :6].T, full[:6])}
        else:  # weights from the planned ZMP's position between the soles
            left, right = (
                np.array([plan[f"plan_{s}_sole_x"][k], plan[f"plan_{s}_sole_y"][k]]) for s in SIDES
            )
            zmp = np.array([plan["plan_zmp_x"][k], plan["plan_zmp_y"][k]])
            share = np.clip(
                1.0 - np.dot(zmp - left, right - left) / np.dot(right - left, right - left), 0.02, 0.98
            )
            A = np.hstack([J["left"][:, :6].T, J["right"][:, :6].T])  # (6, 12)
            W = np.diag([share] * 6 + [1.0 - share] * 6)
            f = W @ A.T @ np.linalg.solve(A @ W @ A.T, full[:6])
            wrenches = {"left": f[:6], "right": f[6:]}
        tau[k] = full[6:] + armature * a[k, 6:]
        for side, f in wrenches.items():
            tau[k] -= J[side][:, 6:].T @ f
    return tau


def main() -> None:
    start = time.perf_counter()
    header("")
    for label, (name, parameters) in WALKS.items():
        print(label)
        robot = jc.load_robot(name)
        errors = [perturbation(robot, seed) for seed in (None, *SEEDS)]
        for passes in (0, DEFAULT_ITERATIONS):
            gait = generate_gait(robot, parameters, dynamics_filter=passes)
            deflection = joint_torques(robot, gait.trajectory) / robot.control.K_P
            fed = gait._replace(trajectory=replace(gait.trajectory, q=gait.trajectory.q + deflection))
            print(row("  --", passes, gait, replays(robot, gait, errors)), flush=True)
            print(row("  ff", passes, gait, replays(robot, fed, errors)), flush=True)
    print(f"Columns as in benchmarks/dynamics_filter.py. ({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
