"""Offline walking pattern generation: footsteps -> ZMP preview control -> whole-body IK,
-> dynamics filter (CoM corrected, IK redone).

The paper's robots replay such precalculated gaits (Sec. I); jacomp then modifies them online.
The CoM height of the cart-table model is the robot's own, in its posture q0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from ..compensator import DEFAULT_T
from ..errors import InvalidParameter, RobotModelError, TrajectoryFormatError, UnreachablePlan
from ..models.robot import Robot
from .dynamics_filter import DEFAULT_ITERATIONS, filter_com
from .files import Trajectory
from .footsteps import SIDES, FootPlan, Footprint, GaitParameters, PlanSamples, plan_footsteps, sample_plan
from .ik import WholeBodyIK
from .preview import PreviewController, PreviewResult
from .zmp import ZmpResidual

__all__ = ["Gait", "generate_gait", "plan_of", "sole_pose", "stance_width"]


class Gait(NamedTuple):
    """A generated walk: the joint trajectory (with base and plan columns) and its ingredients."""

    trajectory: Trajectory
    footplan: FootPlan
    samples: PlanSamples
    preview: PreviewResult
    """The cart-table plan (first stage); the trajectory's CoM is this plus the dynamics filter's
    correction (its ``plan_com_{x,y}`` columns)."""
    ik_residual: float
    """Largest IK residual over all samples and filter passes, m or rad."""
    zmp_residual: ZmpResidual
    """‖multibody ZMP − planned ZMP‖ of the trajectory, m (metadata ``zmp_residual``)."""
    filter_residuals: tuple[ZmpResidual, ...]
    """That residual before the dynamics filter, then after each pass it kept."""


def sole_pose(x: float, y: float, z: float, yaw: float) -> pin.SE3:
    """A flat sole at (x, y, z) with heading yaw."""
    return pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, yaw), np.array([x, y, z]))


def _footprint(robot: Robot, side: str) -> Footprint:
    placement = robot.frame_placement(robot.q0, robot.frame(f"{side}_sole"))
    yaw = math.atan2(placement.rotation[1, 0], placement.rotation[0, 0])
    return Footprint(float(placement.translation[0]), float(placement.translation[1]), yaw)


def stance_width(robot: Robot) -> float:
    """Distance between the sole centres in the posture q0, m."""
    left, right = (_footprint(robot, side) for side in SIDES)
    return math.hypot(left.x - right.x, left.y - right.y)


def _whole_body(
    robot: Robot,
    ik: WholeBodyIK,
    samples: PlanSamples,
    com: NDArray[np.float64],
    height: float,
    on_sample: Callable[[], None],
) -> tuple[NDArray[np.float64], float]:
    """Configurations (N, nq) putting the CoM at (com, height) and the soles on the plan, and the
    largest IK residual."""
    n = len(samples.t)
    q_all = np.empty((n, robot.nq))
    q = robot.q0.copy()
    worst = 0.0
    for k in range(n):
        soles = {side: sole_pose(*samples.feet[side][k]) for side in SIDES}
        yaw = 0.5 * (samples.feet["left"][k, 3] + samples.feet["right"][k, 3])
        result = ik.solve(
            q,
            com=[*com[k], height],
            left=soles["left"],
            right=soles["right"],
            trunk=pin.rpy.rpyToMatrix(0.0, 0.0, yaw),
            support=SIDES[samples.support[k]],
        )
        q = result.q
        worst = max(worst, result.residual)
        q_all[k] = q
        on_sample()
    if worst > 1e-4:
        raise UnreachablePlan(
            f"whole-body IK did not reach the plan (residual {worst:.2g}); the walk is too demanding "
            f"for {robot.name}: shorten the steps, lower the clearance or lengthen the duration"
        )
    return q_all, worst


def generate_gait(
    robot: Robot,
    parameters: GaitParameters = GaitParameters(),
    *,
    T: float = DEFAULT_T,
    dynamics_filter: int = DEFAULT_ITERATIONS,
    on_progress: Callable[[int, int], None] | None = None,
) -> Gait:
    """A walk for ``robot`` sampled at T: joint angles and base pose that realise the plan.

    The CoM comes from ZMP preview control on the cart-table model, corrected by up to
    ``dynamics_filter`` passes of Kajita's dynamics filter (`filter_com`; 0: none) so that the
    multibody ZMP follows the planned ZMP; the whole-body IK is redone on the corrected CoM.
    ``on_progress(k, n)`` counts IK samples over all passes.

    Plan columns kept with the trajectory: ``plan_com_{x,y,z}`` (the corrected CoM),
    ``plan_zmp_{x,y}`` (the planner's ZMP reference), ``plan_{left,right}_sole_{x,y,z,yaw}``,
    ``plan_{left,right}_contact`` (1 on the ground) and ``plan_support`` (0 left, 1 right).
    """
    if not robot.floating_base or not {"left_sole", "right_sole"} <= set(robot.frames):
        raise RobotModelError(
            f"{robot.name} is not a biped with a floating base and left_sole/right_sole frame roles "
            "(it has a fixed base or its description names no soles); gaits are for bipeds"
        )
    if isinstance(dynamics_filter, bool) or not isinstance(dynamics_filter, int) or dynamics_filter < 0:
        raise InvalidParameter(
            f"dynamics_filter must be a whole number of passes >= 0, got {dynamics_filter!r}"
        )
    footplan = plan_footsteps(parameters, left=_footprint(robot, "left"), right=_footprint(robot, "right"))
    if robot.sole_size is not None and footplan.width <= robot.sole_size[1]:
        raise InvalidParameter(
            f"width {footplan.width:.4g} m: {robot.name}'s soles are {robot.sole_size[1]:.4g} m wide, so "
            "the feet would overlap; give a width above that"
        )
    samples = sample_plan(footplan, T)
    com0 = robot.com(robot.q0)
    ground = min(robot.frame_placement(robot.q0, robot.frame(f"{s}_sole")).translation[2] for s in SIDES)
    height = float(com0[2] - ground)
    controller = PreviewController(com_height=height, T=T)
    # the walk starts at rest with the CoM over the ZMP reference (between the feet)
    preview = controller.track(samples.zmp, com0=samples.zmp[0])
    ik = WholeBodyIK(robot)
    n = len(samples.t)
    done, total = 0, n * (1 + dynamics_filter)

    def on_sample() -> None:
        nonlocal done
        done += 1
        if on_progress is not None:
            on_progress(done, total)

    ik_residuals: list[float] = []

    def realise(com: NDArray[np.float64]) -> NDArray[np.float64]:
        try:
            q, residual = _whole_body(robot, ik, samples, com, com0[2], on_sample)
        except UnreachablePlan as exc:  # name the walk's own numbers: which one is too much
            raise UnreachablePlan(
                f"{exc} (this walk: step length {parameters.length:g} m, width {footplan.width:g} m, "
                f"clearance {parameters.clearance:g} m, step time {parameters.duration:g} s; narrow the "
                f"width if it is beyond the legs' reach)"
            ) from None
        ik_residuals.append(residual)
        return q

    filtered = filter_com(
        robot,
        controller,
        samples.zmp,
        preview.com,
        realise(preview.com),
        realise=realise,
        iterations=dynamics_filter,
    )
    if on_progress is not None and done < total:  # the filter stopped early
        on_progress(total, total)
    q_all = filtered.q
    plan = {
        "plan_com_x": filtered.com[:, 0],
        "plan_com_y": filtered.com[:, 1],
        "plan_com_z": np.full(n, com0[2]),
        "plan_zmp_x": samples.zmp[:, 0],
        "plan_zmp_y": samples.zmp[:, 1],
    }
    for side in SIDES:
        for i, axis in enumerate(("x", "y", "z", "yaw")):
            plan[f"plan_{side}_sole_{axis}"] = samples.feet[side][:, i]
        plan[f"plan_{side}_contact"] = samples.contact[side].astype(float)
    plan["plan_support"] = samples.support.astype(float)
    p = parameters
    metadata = {
        "robot": robot.name,
        "period": repr(T),
        "generator": (
            f"jacomp gait: steps={p.steps} length={p.length} width={footplan.width:.4f} "
            f"duration={p.duration} double_support={p.double_support} clearance={p.clearance} "
            f"turn={p.turn} dynamics_filter={filtered.iterations}"
        ),
        "zmp_residual": filtered.residual.metadata_value(),
    }
    trajectory = Trajectory(
        t=samples.t,
        joint_names=robot.joint_names,
        q=q_all[:, robot.idx_q],
        base=q_all[:, :7],
        plan=plan,
        metadata=metadata,
    )
    return Gait(
        trajectory,
        footplan,
        samples,
        preview,
        ik_residuals[filtered.iterations],  # the IK of the kept pass
        filtered.residual,
        filtered.residuals,
    )


def plan_of(trajectory: Trajectory) -> dict[str, NDArray[np.float64]]:
    """The plan columns of a generated trajectory; `TrajectoryFormatError` if it has none."""
    needed = ["plan_com_x", "plan_com_y", "plan_com_z", "plan_support"]
    missing = [c for c in needed if c not in trajectory.plan]
    if missing:
        raise TrajectoryFormatError(
            trajectory.metadata.get("source", "<trajectory>"),
            f"the trajectory has no walking plan (missing {', '.join(missing)}); "
            "generate it with 'jacomp gait' to keep the plan columns",
        )
    return dict(trajectory.plan)
