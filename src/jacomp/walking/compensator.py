"""Jacobi Compensation of a precalculated walk (Secs. I, II, VI), driven by its plan columns.

At every sample the stance sole of the plan is the compensator's support (its 6-D constraint is
eliminated, see `jacomp.stack`); the other sole is a 6-D constraint that keeps it on its planned
motion relative to the stance sole (the swing foot still swings as planned; in double support
the second sole stays on the ground); a CoM (x, y) task tracks the reference of a
`jacomp.walking.feedback` law. The constraint velocity is c = K_c e, with e the pose of the
other sole relative to the stance sole at q_t minus that at the command q_t + Δq (computed on
the model, not measured): a velocity-level constraint alone drifts, because a Δq that tilts the
stance leg moves the swing sole differently as the swing leg moves (closed-loop inverse
kinematics, Siciliano and Sciavicco). Δq is carried over when the support
switches, so q_d stays continuous, and a posture task in the null space pulls Δq back toward
zero (`FeedbackGains.posture_gain`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .._validation import non_negative
from ..compensator import Backend, Compensator, Correction
from ..errors import RobotModelError
from ..inverses import Inverse, SRInverse
from ..models.robot import Robot
from ..sim.sensors import Measurement
from ..support import sole_corners
from ..tasks import ComTask, Constraint, FrameTask, Task
from ..trajectory.files import Trajectory
from ..trajectory.footsteps import SIDES
from .attitude import BodyAttitude, planned_tilts
from .estimator import RobotState, StateEstimator
from .feedback import (
    STILL_DISTANCE,
    Feedback,
    FeedbackGains,
    FeedbackLaw,
    Phase,
    Reference,
    default_feedback,
    warn_above_limits,
)
from .foot_damping import FootDamping
from .landing import LOADED_RATIO, LandingAttitude
from .plan import WalkPlan
from .stepping import StepAdjustment, SwingOffset, resolve_stepping

__all__ = ["CONSTRAINT_GAIN", "WalkCorrection", "WalkingCompensator"]

CARRY_TIME = 0.3
"""Time constant, s, with which the CoM reference moves from the old stance sole's frame of the
plan to the new one's after a support switch: a foot that landed off its plan (an adjusted step)
would otherwise make the reference jump by as much."""

DCM_FILTER_TIME = 0.02
"""Time constant of the low-pass on the DCM disturbance that step adjustment uses, s."""

CONSTRAINT_GAIN = 50.0
"""K_c of the other sole's constraint, 1/s: 20 % of the commanded pose error per 4 ms sample."""


class WalkCorrection(NamedTuple):
    """One sample of the walking compensator: the command, the state it saw and its reference."""

    q_d: NDArray[np.float64]
    """Desired joint positions (n,), rad."""
    v_d: NDArray[np.float64]
    """Desired joint velocities (n,), rad/s."""
    correction: Correction
    """The underlying `Compensator` sample (Δq, q̇_c, task errors, conditioning)."""
    state: RobotState
    """The estimated state."""
    reference: Reference
    """The feedback law's CoM reference (world frame of the estimate)."""
    support: int
    """Stance sole, 0 left, 1 right."""
    com_plan: NDArray[np.float64]
    """The plan's CoM carried onto the measured stance sole (2,), m."""
    zmp_plan: NDArray[np.float64]
    """The plan's ZMP carried onto the measured stance sole (2,), m."""
    dcm: NDArray[np.float64]
    """Estimated DCM ξ = c + ċ/ω (2,), m."""
    dcm_plan: NDArray[np.float64]
    """The plan's DCM carried onto the measured stance sole (2,), m."""
    swing_offset: NDArray[np.float64]
    """Offset of the other sole's target from its plan, stance sole frame (2,), m (the swing leg
    moved outward, or a step adjusted)."""
    plan_sample: int
    """The plan's sample this command follows: the loop's own, or ahead of it once the plan has
    caught up with an early touchdown (`StepAdjustment.catch_up`)."""


class WalkingCompensator:
    """Compensates a walk of a floating-base biped from its estimated state.

    ``trajectory`` carries the plan columns of `jacomp.trajectory.gait.generate_gait`;
    ``feedback`` names the CoM law (`jacomp.walking.feedback`) and ``gains`` its gains, both
    by default from the robot description's ``[walking]`` (`FeedbackGains.for_robot`); a gain
    above the description's measured safe limit warns (`GainWarning`). ``estimator`` turns
    measurements into states (`StateEstimator`, or `GroundTruth` for diagnosis). With
    ``gains.attitude_gain`` > 0 each stack also holds the base's roll and pitch to the plan's as
    the IMU measures them (`jacomp.walking.attitude`).
    ``swing_outward`` (m) moves the swing leg outward (Sec. III): over the first step the other
    sole's target relative to the stance sole moves that far outward, and every later step lands
    that much wider than planned, so that a swing foot clears a stance foot it would strike.
    ``stepping`` (a `StepAdjustment`, True for the robot's or the default one, False for none,
    None for the description's ``[walking] stepping``) moves the landing point of each swing
    toward where the measured DCM says the robot must land (`jacomp.walking.stepping`).
    ``backend`` runs the two compensators' step in Python or the C++ core (`jacomp.Compensator`
    and its default).

    After a step that raises (a non-finite input, a joint limit with policy ``"raise"``), the
    command of that sample was not given but the estimator and the laws have taken the sample in:
    call `reset` before the walk goes on.
    """

    def __init__(
        self,
        robot: Robot,
        trajectory: Trajectory,
        *,
        feedback: Feedback | None = None,
        gains: FeedbackGains | None = None,
        estimator: StateEstimator | None = None,
        inverse: Inverse | None = None,
        swing_outward: float = 0.0,
        stepping: StepAdjustment | bool | None = None,
        backend: Backend | None = None,
    ) -> None:
        if (
            not robot.floating_base
            or robot.sole_size is None
            or not {"left_sole", "right_sole"} <= set(robot.frames)
        ):
            raise RobotModelError(
                f"{robot.name}: walking compensation needs a floating base, left_sole and right_sole frame "
                "roles and a [soles] size in its description"
            )
        self.robot = robot
        self.swing_outward = non_negative(swing_outward, "swing_outward (m)")
        self.stepping = resolve_stepping(robot, stepping)
        self.plan = WalkPlan.of(trajectory)
        self.T = self.plan.T
        if gains is None:
            gains = FeedbackGains.for_robot(robot)
        else:
            warn_above_limits(robot, gains)
        self.gains = gains
        feedback = default_feedback(robot) if feedback is None else feedback
        self.law = FeedbackLaw(feedback, self.gains, omega=self.plan.omega, T=self.T)
        self.estimator = StateEstimator(robot) if estimator is None else estimator
        self._soles = tuple(robot.frame(f"{side}_sole") for side in SIDES)
        inverse = SRInverse() if inverse is None else inverse
        configurations = trajectory.configurations(robot)
        tilts = planned_tilts(configurations) if self.gains.attitude_gain > 0.0 else None
        self._com_tasks = []
        self._attitudes: list[BodyAttitude] = []
        self._compensators = []
        self._constraints = []
        for stance in (0, 1):
            com = ComTask(robot, axes="xy", gain_p=self.gains.gain_p, gain_d=self.gains.gain_d)
            other = Constraint(FrameTask(robot, self._soles[1 - stance], axes="xyz", angular_axes="xyz"))
            self._com_tasks.append(com)
            self._constraints.append(other)
            tasks: list[Task] = [com]
            if tilts is not None:
                self._attitudes.append(BodyAttitude(robot, tilts, self.gains))
                tasks.append(self._attitudes[-1].task)
            self._compensators.append(
                Compensator(
                    robot,
                    tasks,
                    [other],
                    T=self.T,
                    inverse=inverse,
                    support=self._soles[stance],
                    posture_gain=self.gains.posture_gain,
                    backend=backend,
                )
            )
        self._stance = int(self.plan.support[0])
        self._q0 = configurations[0]
        self._data = robot.model.createData()
        self._sole_ids = tuple(robot.frame_id(frame) for frame in self._soles)
        self._q_model = self._q0.copy()
        lifted = np.flatnonzero(~self.plan.contact.all(axis=0))
        self._first_step = int(lifted[0]) if lifted.size else len(self.plan)
        travel = np.linalg.norm(self.plan.com[:, :2] - self.plan.com[0, :2], axis=1)  # (N,), m
        moved = np.flatnonzero(travel > STILL_DISTANCE)
        self._first_motion = min(int(moved[0]) if moved.size else len(self.plan), self._first_step)
        self._swing_progress, self._swing_remaining, self._planned_landing, self._touchdown = (
            _single_supports(self.plan)
        )
        self._last_touchdown = int(self._touchdown.max())  # of the plan's last step
        self._swing = SwingOffset()
        self._landing = LandingAttitude(gain=self.gains.landing_gain, T=self.T)
        damping = self.gains.foot_damping
        self._foot_damping = FootDamping(robot, damping=damping, T=self.T) if damping > 0.0 else None
        self._loaded_force = LOADED_RATIO * float(
            sum(i.mass for i in robot.model.inertias) * -robot.model.gravity.linear[2]
        )
        self._reset_stepping()
        self._carry_decay = math.exp(-self.T / CARRY_TIME)
        self._sole_width = robot.sole_size[1] if robot.sole_size is not None else 0.0
        # q_t, q̇_t of the plan's sample once it runs ahead, rows contiguous: the core reads them as given
        ordered = trajectory.for_robot(robot)
        self._q_plan = np.ascontiguousarray(ordered.q)
        self._v_plan = np.ascontiguousarray(ordered.velocities())

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the task rows of the compensator."""
        return self._compensators[0].labels

    @property
    def feedback(self) -> Feedback:
        """The feedback law in use."""
        return self.law.feedback

    def reset(self) -> None:
        """Start the walk: Δq = 0, the estimator at the trajectory's first configuration."""
        self._stance = int(self.plan.support[0])
        for compensator in self._compensators:
            compensator.reset()
        self.law.reset()
        self._swing.reset()
        self._landing.reset()
        if self._foot_damping is not None:
            self._foot_damping.reset()
        self._reset_stepping()
        self.estimator.reset(self._q0, self._stance)

    def _reset_stepping(self) -> None:
        """The step adjustment's state back to the start of a walk: no target, no DCM error."""
        self._stepping_target = np.zeros(2)
        self._dcm_error, self._commanded_previous, self._dcm_stance = np.zeros(2), np.zeros(2), -1
        self._dcm_steady = np.zeros(2)
        self._carry_shift = np.zeros(2)
        self._lead, self._catching, self._loaded = 0, -1, np.zeros(2, dtype=bool)

    def step(
        self, k: int, *, q_t: NDArray[np.float64], v_t: NDArray[np.float64], measurement: Measurement
    ) -> WalkCorrection:
        """The command at sample k of the plan for the precalculated q_t, q̇_t and a measurement.

        Once a swing foot has landed early and the plan caught up (`StepAdjustment.catch_up`),
        the plan's sample is ahead of k, and q_t, q̇_t are the walker's trajectory's there (q̇_t
        times the plan's rate while it catches up): `WalkCorrection.plan_sample` says which."""
        plan = self.plan
        k, rate = self._clock(k)
        if self._lead:
            q_t = self._q_plan[k]
            v_t = rate * self._v_plan[k]
        stance = int(plan.support[k])
        switched = stance != self._stance
        if switched:  # hand Δq over: q_d is continuous across the switch
            self._compensators[stance].reset(dq=self._compensators[self._stance].dq)
            self._swing.switch(float(plan.soles[stance, k, 3] - plan.soles[self._stance, k, 3]))
            self._landing.switch()
        state = self.estimator.update(measurement, stance)
        carry = _Carry(plan.soles[stance, k], state.soles[stance])
        if switched:  # the plan is carried from another sole now: no jump in the reference
            before = _Carry(plan.soles[self._stance, k], state.soles[self._stance])
            self._carry_shift += before.point(plan.com[k, :2]) - carry.point(plan.com[k, :2])
            self._stance = stance
        self._carry_shift *= self._carry_decay
        com_plan = carry.point(plan.com[k, :2]) + self._carry_shift
        zmp_plan = carry.point(plan.zmp[k])
        dcm_plan = carry.point(plan.dcm(k))
        if self.law.feedback == "dcm":  # the only law that clips to the support polygon
            on_ground = [state.soles[i] for i in (0, 1) if plan.contact[i, k]]
            corners = np.vstack([sole_corners(self.robot, s)[:, :2] for s in on_ground])
        else:
            corners = np.empty((0, 2))
        phase = self._phase(stance, k)
        reference = self.law.reference(
            phase,
            com_plan=com_plan,
            com_velocity_plan=carry.vector(plan.com_velocity[k, :2]),
            zmp_plan=zmp_plan,
            com=state.com[:2],
            com_velocity=state.com_velocity[:2],
            zmp=state.zmp,
            support=corners,
        )
        compensator = self._compensators[stance]
        # the CoM task acts on the commanded posture, in the stance sole's frame: kinematics only,
        # no loop through the servos, the ground and the IMU; the law's offset carries the feedback
        commanded_com, commanded_other = self._commanded(stance, q_t + compensator.dq)
        shortfall, commanded = self._com_shortfall(stance, k, commanded_com, state.soles[stance])
        self._com_tasks[stance].set_target(
            state.com[:2] + shortfall + reference.offset, reference.com_velocity
        )
        if self._attitudes:
            self._attitudes[stance].set_target(k, state.q)
        dcm = state.com[:2] + state.com_velocity[:2] / plan.omega
        offset, offset_rate = self._swing_offset(
            stance, k, self._dcm_disturbance(stance, dcm, commanded, state), state.soles[stance]
        )
        outward = np.array([offset[0], offset[1], 0.0])
        swing = 1 - stance if np.isfinite(self._swing_progress[k]) else None
        loaded = state.normal_force > self._loaded_force
        self._loaded = loaded
        tilt_rate = self._landing.update(state.soles, swing=swing, loaded=loaded)
        error = self._relative_error(
            stance, q_t, commanded_other, state.soles[stance], outward, self._landing.value
        )
        velocity = CONSTRAINT_GAIN * error
        velocity[:3] += state.soles[stance].rotation @ np.array([offset_rate[0], offset_rate[1], 0.0])
        velocity[3:5] += tilt_rate
        self._constraints[stance].set_velocity(velocity)
        if self._foot_damping is not None:  # before the step: a non-finite wrench leaves Δq as it was
            yield_rate = self._foot_damping.update(measurement.wrenches, state.normal_force, loaded=loaded)
        correction = compensator.step(q_t=q_t, v_t=v_t, q_a=state.q, v_a=state.v)
        q_d, v_d = correction.q_d, correction.v_d
        if self._foot_damping is not None:  # outside the stack (jacomp.walking.foot_damping)
            offsets, rates = self._foot_damping.joint_offsets(q_d, yield_rate)
            limits = compensator.limits
            q_d = np.clip(q_d + offsets, limits.lower, limits.upper)
            v_d = np.clip(v_d + rates, -limits.velocity, limits.velocity)
        return WalkCorrection(
            q_d,
            v_d,
            correction,
            state,
            reference,
            stance,
            com_plan,
            zmp_plan,
            dcm,
            dcm_plan,
            offset,
            k,
        )

    def _clock(self, k: int) -> tuple[int, float]:
        """The plan's sample for loop sample k and the plan's rate: ahead of the loop's clock
        after a swing foot bore weight before its touchdown (`StepAdjustment.catch_up`)."""
        stepping, last = self.stepping, len(self.plan) - 1
        j = min(k + self._lead, last)
        if stepping is None or stepping.catch_up <= 1:
            return j, 1.0
        progress = self._swing_progress[j]
        if self._catching < 0 and np.isfinite(progress) and progress >= 0.5:
            swing = 1 - int(self.plan.support[j])
            if self._loaded[swing]:
                self._catching = int(self._touchdown[j])
        if self._catching >= 0:
            extra = min(int(stepping.catch_up) - 1, self._catching - j)
            self._lead += extra
            j = min(k + self._lead, last)
            if j >= self._catching:
                self._catching = -1
            return j, float(extra + 1)
        return j, 1.0

    def _swing_offset(
        self, stance: int, k: int, dcm_error: NDArray[np.float64], stance_sole: pin.SE3
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The other sole's offset from its plan and its rate, stance sole frame (2,) each."""
        progress = self._swing_progress[k]
        single = np.isfinite(progress)
        if single and progress == 0.0:
            self._swing.lift_off()
        away = -1.0 if stance == 0 else 1.0
        target = np.array([0.0, away * self.swing_outward])
        if single and self.stepping is not None and progress < 1.0 - self.stepping.freeze:
            local = _turn(dcm_error, -_heading(stance_sole))  # into the stance sole's frame
            final = bool(self._touchdown[k] == self._last_touchdown)
            shift = self.stepping.shift(
                local, omega=self.plan.omega, remaining=self._swing_remaining[k], final=final
            )
            landing = self._planned_landing[k]
            target = target + self.stepping.bound(
                shift, stance=stance, planned_landing=landing + target, sole_width=self._sole_width
            )
            self._stepping_target = target
        elif single and self.stepping is not None:
            target = self._stepping_target  # frozen over the end of the swing
        speed = None if self.stepping is None else self.stepping.speeds
        return self._swing.update(
            progress=float(progress) if single else None, target=target, T=self.T, speed=speed
        )

    def _relative_error(
        self,
        stance: int,
        q_t: NDArray[np.float64],
        commanded: pin.SE3,
        stance_sole: pin.SE3,
        outward: NDArray[np.float64],
        tilt: NDArray[np.float64],
    ) -> NDArray[np.float64]:
        """Pose of the other sole relative to the stance sole at q_t (shifted ``outward``, m in the
        stance sole's frame, and tilted by ``tilt``, rad about world x and y) minus ``commanded``,
        that at q_t + Δq (6,), in world-aligned axes (position m, rotation vector rad)."""
        rotation = stance_sole.rotation
        planned = self._relative_pose(stance, q_t)
        planned.translation = planned.translation + outward
        if tilt.any():
            turn = rotation.T @ pin.exp3(np.array([tilt[0], tilt[1], 0.0])) @ rotation
            planned.rotation = turn @ planned.rotation
        return np.concatenate(
            [
                rotation @ (planned.translation - commanded.translation),
                rotation @ pin.log3(planned.rotation @ commanded.rotation.T),
            ]
        )

    def _phase(self, stance: int, k: int) -> Phase:
        contact = self.plan.contact[:, k]
        return Phase(stance, not contact[1 - stance], k >= self._first_step, k >= self._first_motion)

    def _dcm_disturbance(
        self, stance: int, dcm: NDArray[np.float64], commanded: NDArray[np.float64], state: RobotState
    ) -> NDArray[np.float64]:
        """The measured DCM minus that of the commanded motion (2,), both relative to the stance
        sole in gravity-aligned world axes, less its steady part (`StepAdjustment.steady_time`),
        low-passed over `DCM_FILTER_TIME`: what the robot
        does beyond its command (a push, tipping on a sole edge). The command's own motion, the
        swing leg's included, is subtracted, so that moving the swing foot does not feed back."""
        if stance != self._dcm_stance:  # a new reference point: restart the command's derivative
            self._commanded_previous, self._dcm_stance = commanded.copy(), stance
        velocity = (commanded - self._commanded_previous) / self.T
        self._commanded_previous = commanded.copy()
        measured = dcm - state.soles[stance].translation[:2]
        raw = measured - (commanded + velocity / self.plan.omega)
        steady_time = self.stepping.steady_time if self.stepping is not None else 0.0
        if steady_time > 0.0:  # the steady part (a slope, encoder offsets) is not stepped on
            self._dcm_steady += (self.T / (steady_time + self.T)) * (raw - self._dcm_steady)
            raw = raw - self._dcm_steady
        self._dcm_error += (self.T / DCM_FILTER_TIME) * (raw - self._dcm_error)
        return self._dcm_error.copy()

    def _commanded(self, stance: int, q_joints: NDArray[np.float64]) -> tuple[NDArray[np.float64], pin.SE3]:
        """At the commanded posture q_joints: the CoM in the stance sole's frame (3,), m, and the
        other sole's placement relative to the stance sole (one kinematics pass for both)."""
        model, data, q = self.robot.model, self._data, self._q_model
        q[self.robot.idx_q] = q_joints
        com = pin.centerOfMass(model, data, q, False)  # the forward kinematics on the way
        sole = pin.updateFramePlacement(model, data, self._sole_ids[stance])
        other = pin.updateFramePlacement(model, data, self._sole_ids[1 - stance])
        return sole.rotation.T @ (com - sole.translation), sole.actInv(other)

    def _com_shortfall(
        self, stance: int, k: int, commanded: NDArray[np.float64], stance_sole: pin.SE3
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Planned minus ``commanded`` CoM (2,), both relative to their stance sole in its frame,
        turned to world axes by the measured heading of the stance sole; and the commanded CoM
        relative to the stance sole in those axes (2,), m."""
        planned_sole = self.plan.soles[stance, k]
        planned = _turn(self.plan.com[k, :2] - planned_sole[:2], -planned_sole[3])
        heading = _heading(stance_sole)
        return _turn(planned - commanded[:2], heading), _turn(commanded[:2], heading)

    def _relative_pose(self, stance: int, q_joints: NDArray[np.float64]) -> pin.SE3:
        model, data, q = self.robot.model, self._data, self._q_model
        q[self.robot.idx_q] = q_joints
        pin.forwardKinematics(model, data, q)
        stance_sole = pin.updateFramePlacement(model, data, self._sole_ids[stance])
        other = pin.updateFramePlacement(model, data, self._sole_ids[1 - stance])
        return stance_sole.actInv(other)


def _single_supports(
    plan: WalkPlan,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.intp]]:
    """Per sample of each single support: progress τ in [0, 1), time left to touchdown (s), the
    other sole's planned landing relative to the stance sole in its frame (2,), NaN elsewhere;
    and the touchdown's sample (the next double support's first), -1 elsewhere."""
    n = len(plan)
    progress, remaining = np.full(n, np.nan), np.full(n, np.nan)
    landing = np.full((n, 2), np.nan)
    touchdowns = np.full(n, -1, dtype=np.intp)
    single = ~np.all(plan.contact, axis=0)
    k = 0
    while k < n:
        if not single[k]:
            k += 1
            continue
        end = k
        while end < n and single[end]:
            end += 1
        progress[k:end] = (np.arange(k, end) - k) / (end - k)
        remaining[k:end] = (end - np.arange(k, end)) * plan.T
        stance = int(plan.support[k])
        touchdown = min(end, n - 1)
        touchdowns[k:end] = touchdown
        x, y, _, yaw = plan.soles[stance, touchdown]
        landing[k:end] = _turn(plan.soles[1 - stance, touchdown, :2] - np.array([x, y]), -yaw)
        k = end
    return progress, remaining, landing, touchdowns


def _heading(placement: pin.SE3) -> float:
    """Yaw of a frame's x axis in the world's horizontal plane, rad."""
    return math.atan2(placement.rotation[1, 0], placement.rotation[0, 0])


def _turn(vector: NDArray[np.float64], yaw: float) -> NDArray[np.float64]:
    """The horizontal ``vector`` (2,) rotated by ``yaw`` rad."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])


class _Carry:
    """Carries plan points from the planned stance sole onto the measured one (position, yaw)."""

    def __init__(self, planned: NDArray[np.float64], measured: pin.SE3) -> None:
        c, s = math.cos(_heading(measured) - planned[3]), math.sin(_heading(measured) - planned[3])
        self._rotation = np.array([[c, -s], [s, c]])
        self._planned = planned[:2]
        self._measured = measured.translation[:2]

    def point(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._measured + self._rotation @ (x - self._planned)

    def vector(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._rotation @ v
