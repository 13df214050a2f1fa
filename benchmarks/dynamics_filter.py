"""Open-loop MuJoCo replays of 10-step walks before and after Kajita's dynamics filter.

    python benchmarks/dynamics_filter.py

For each walk and number of filter passes (0: the cart-table plan alone, the baseline): the
multibody-ZMP residual of the generated trajectory, ‖p_multibody − p_plan‖ (median, worst), then
replays under the robots' position servos (`play(robot, trajectory, JointPD(robot))`) on the
nominal plant and on SEEDS perturbed plants (every MuJoCo body's mass and inertia scaled by
1 + 5 % · N(0, 1), encoder offsets 1 mrad · N(0, 1) per joint; the same perturbations for every
walk and pass). Per replay: the fraction of samples with the centre of pressure within 1 mm of a
sole edge, the worst and median ZMP margin, whether it fell, and the distance of the base from
its planned final position.

A second table replays the G1 walk with the servo damping of its description (K_D 150) and with
the earlier K_D 30, which left the whole body rocking on its ankles with a damping ratio of 0.07.
"""

from __future__ import annotations

import time

import numpy as np

import jacomp as jc
from jacomp.sim import JointPD, ModelErrors, MujocoPlant
from jacomp.sim.playback import Playback, play
from jacomp.trajectory.dynamics_filter import DEFAULT_ITERATIONS
from jacomp.trajectory.footsteps import GaitParameters
from jacomp.trajectory.gait import Gait, generate_gait

WALKS = {
    "biped17": ("biped17", GaitParameters(steps=10, length=0.06)),
    "talos 0.5s": ("talos", GaitParameters(steps=10, length=0.1)),
    "talos 0.8s": (
        "talos",
        GaitParameters(steps=10, length=0.1, duration=0.8, double_support=0.2, clearance=0.05),
    ),
    "g1": ("g1", GaitParameters(steps=10, length=0.06)),
    "g1 0.8s": ("g1", GaitParameters(steps=10, length=0.06, duration=0.8, double_support=0.2)),
}
PASSES = (0, 1, 2, 3)
SEEDS = (1, 2, 3, 4)
MASS_SPREAD = 0.05
ENCODER_SPREAD = 1e-3  # rad
G1_DAMPING = (30.0, 150.0)  # K_D, N m s/rad


def perturbation(robot: jc.Robot, seed: int | None) -> ModelErrors:
    """No error for ``seed=None``, else seeded per-body mass scales and encoder offsets."""
    if seed is None:
        return ModelErrors()
    rng = np.random.default_rng(seed)
    model = MujocoPlant(robot).model
    bodies = [model.body(i).name for i in range(1, model.nbody)]
    scales = np.clip(1.0 + MASS_SPREAD * rng.standard_normal(len(bodies)), 0.8, 1.2)
    offsets = ENCODER_SPREAD * rng.standard_normal(robot.n_joints)
    return ModelErrors(mass_scale=dict(zip(bodies, scales.tolist())), encoder_offset=tuple(offsets))


def replays(
    robot: jc.Robot, gait: Gait, errors: list[ModelErrors], K_D: float | None = None
) -> list[Playback]:
    return [
        play(robot, gait.trajectory, JointPD(robot, K_D=K_D), plant=MujocoPlant(robot, errors=e))
        for e in errors
    ]


def row(label: str, passes: int, gait: Gait, runs: list[Playback]) -> str:
    """Nominal replay first, then the perturbed ones: nominal value [mean or worst of all]."""
    plan_end = gait.trajectory.base[-1, :3]
    edge = np.array([r.edge_fraction for r in runs])
    worst = np.array([r.worst_zmp_margin for r in runs])
    median = np.array([r.median_zmp_margin for r in runs])
    fell = sum(r.fell for r in runs)
    drift = np.array([np.linalg.norm(r.base_final - plan_end) for r in runs])
    mm = 1e3
    residual = gait.zmp_residual
    return (
        f"{label:<11} {passes:>2} {len(gait.filter_residuals) - 1:>4} "
        f"{residual.median * mm:>7.2f} {residual.worst * mm:>6.1f} | "
        f"{edge[0]:>5.3f} [{edge.mean():.3f}] {worst[0] * mm:>6.1f} [{worst.min() * mm:>5.1f}] "
        f"{median[0] * mm:>5.1f} [{median.mean() * mm:>4.1f}] {fell:>2}/{len(runs)} "
        f"{drift[0] * mm:>5.0f} [{drift.mean() * mm:>4.0f}]"
    )


def header(first: str) -> None:
    print(
        f"{first:<11} {'passes':>2} {'kept':>4} {'res.med':>7} {'worst':>6} | {'edge frac.':>13} "
        f"{'worst margin':>14} {'med. margin':>12} {'falls':>5} {'base err.':>12}"
    )
    print(f"{'':<11} {'':>6} {'':>4} {'mm':>7} {'mm':>6} | {'':>13} {'mm':>14} {'mm':>12} {'':>5} {'mm':>12}")


def main() -> None:
    start = time.perf_counter()
    header("walk")
    for label, (name, parameters) in WALKS.items():
        robot = jc.load_robot(name)
        errors = [perturbation(robot, seed) for seed in (None, *SEEDS)]
        for passes in PASSES:
            gait = generate_gait(robot, parameters, dynamics_filter=passes)
            print(row(label, passes, gait, replays(robot, gait, errors)), flush=True)
    print()
    header("g1, K_D")
    robot = jc.load_robot("g1")
    errors = [perturbation(robot, seed) for seed in (None, *SEEDS)]
    for passes in (0, DEFAULT_ITERATIONS):
        gait = generate_gait(robot, WALKS["g1"][1], dynamics_filter=passes)
        for K_D in G1_DAMPING:
            print(row(f"{K_D:g}", passes, gait, replays(robot, gait, errors, K_D)), flush=True)
    print(
        f"res.: ‖multibody ZMP − planned ZMP‖ of the generated trajectory; kept: filter passes kept.\n"
        f"Replays: nominal plant [in brackets: mean over the nominal and {len(SEEDS)} perturbed plants; "
        f"for the worst margin, the worst of them]; falls counted over all {1 + len(SEEDS)}.\n"
        f"edge frac.: samples with the CoP within 1 mm of a sole edge; base err.: ‖base − planned "
        f"base‖ at the end. ({time.perf_counter() - start:.0f} s)"
    )


if __name__ == "__main__":
    main()
