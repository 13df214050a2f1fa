"""The closed loop of Fig. 5: compensator at period T, joint PD and physics at the plant's rate."""

from __future__ import annotations

import csv
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import positive
from ..atomic import replacing
from ..compensator import DEFAULT_T, Compensator
from ..errors import InvalidParameter, NonFiniteValue, ShapeMismatch
from ..support import support_margin
from .pd import JointPD
from .plant import MujocoPlant
from .sensors import Sensors

if TYPE_CHECKING:  # the walking compensator is a controller above the plant: no import at run time
    from ..walking.compensator import WalkCorrection, WalkingCompensator

__all__ = ["SimulationLog", "simulate"]

_WALK_COLUMNS = (
    "support",
    "com_plan_x",
    "com_plan_y",
    "com_est_x",
    "com_est_y",
    "com_ref_x",
    "com_ref_y",
    "zmp_plan_x",
    "zmp_plan_y",
    "zmp_meas_x",
    "zmp_meas_y",
    "zmp_cmd_x",
    "zmp_cmd_y",
    "dcm_x",
    "dcm_y",
    "dcm_plan_x",
    "dcm_plan_y",
    "offset_x",
    "offset_y",
    "base_est_x",
    "base_est_y",
    "base_est_z",
    "swing_offset_x",
    "swing_offset_y",
)
"""Walking-compensator columns of a log: plan and estimate in the estimate's world frame (m)."""


@dataclass
class SimulationLog:
    """One row per compensator sample; ``columns`` maps CSV column names to arrays (N,).

    ``configurations`` (N, nq) holds the measured configurations (for rendering; not in the CSV).
    """

    columns: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    configurations: NDArray[np.float64] | None = None

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.columns[name]

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()), ()))

    def matrix(self, names: Iterable[str]) -> NDArray[np.float64]:
        """The named columns side by side (N, len(names))."""
        return np.column_stack([self.columns[n] for n in names])

    def write_csv(self, path: str | Path, names: Iterable[str] | None = None) -> Path:
        """Write the log (or the named columns) as CSV with a header row."""
        path = Path(path)
        names = list(self.columns if names is None else names)
        with replacing(path) as temporary, temporary.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(names)
            writer.writerows(self.matrix(names).tolist())
        return path


def _reference(value: ArrayLike, n_samples: int, n: int, name: str) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=float)
    if not np.isfinite(array).all():  # a reference may go to the PD without a compensator
        raise NonFiniteValue(f"{name}: NaN or Inf in the reference")
    if array.shape == (n,):
        return np.broadcast_to(array, (n_samples, n))
    if array.shape != (n_samples, n):
        raise ShapeMismatch(
            f"{name}: expected ({n},) for a constant reference or ({n_samples}, {n}) samples, "
            f"got {array.shape}"
        )
    return array


def simulate(
    plant: MujocoPlant,
    pd: JointPD,
    compensator: Compensator | None,
    *,
    q_t: ArrayLike,
    v_t: ArrayLike | None = None,
    duration: float,
    frames: Iterable[str] = (),
    contacts: bool = False,
    before_step: Callable[[int], None] | None = None,
    stop: Callable[[MujocoPlant], bool] | None = None,
    on_sample: Callable[[int, int], None] | None = None,
    walker: WalkingCompensator | None = None,
    sensors: Sensors | None = None,
) -> SimulationLog:
    """Run the loop from the plant's current state for ``duration`` seconds.

    Per joint the log has ``<joint>`` (measured q_a), ``<joint>_d`` (q_d), ``<joint>_dot`` (q̇_a),
    ``<joint>_dot_d`` (q̇_d) and ``<joint>_dot_t`` (the reference q̇_t), so q̇_c = q̇_d - q̇_t.

    At t_k = k T the compensator maps the measured state and the reference q_t[k], q̇_t[k]
    (n,) each, or one constant (n,) vector) to (q_d, q̇_d); both are held while the PD runs at
    every physics step. Without a compensator, q_d = q_t (plain playback, T = DEFAULT_T).
    ``frames`` are plant sites whose world positions are logged as ``<frame>_x``, ``_y``,
    ``_z``; a floating base adds ``base_x``, ``base_y``, ``base_z``. With ``contacts`` the
    floor's centre of pressure (the ZMP on flat ground) is logged as ``zmp_x``, ``zmp_y``, its
    margin in the polygon of the soles in contact as ``zmp_margin`` (m), the normal force as
    ``contact_force`` (N) and ``feet_touch`` (1 while one sole strikes the other).
    ``before_step(k)`` runs before sample k (to move targets or switch the support);
    ``stop(plant)`` ends the run early when it returns True (e.g. a fall), and the log then
    holds the samples so far. ``on_sample(k, N)`` is called after every sample (progress).

    A floating base also logs the plant's true CoM, ``com_x``, ``com_y``, ``com_z``. A
    ``walker`` (`jacomp.walking.WalkingCompensator`, instead of ``compensator``) is fed from
    ``sensors`` (default: noise-free `Sensors` of the plant) and adds the columns of its plan,
    estimate and reference: ``support``, ``com_plan_*``, ``com_est_*``, ``com_ref_*``,
    ``zmp_plan_*``, ``zmp_meas_*``, ``zmp_cmd_*``, ``dcm_*``, ``dcm_plan_*``, ``offset_*``,
    ``base_est_*`` and ``swing_offset_*`` (m), with its task errors, ``condition`` and
    ``qdot_c_norm``.
    """
    robot = plant.robot
    if walker is not None and compensator is not None:
        raise InvalidParameter("give a compensator or a walker, not both")
    if walker is not None:
        walker.reset()
        sensors = Sensors(plant, T=walker.T) if sensors is None else sensors
        sensors.reset()
    controller = walker if walker is not None else compensator
    T = controller.T if controller is not None else DEFAULT_T
    substeps = round(T / plant.timestep)
    if substeps < 1 or abs(substeps * plant.timestep - T) > 1e-9:
        raise InvalidParameter(
            f"the sample period T = {T} s must be a multiple of the plant timestep {plant.timestep} s"
        )
    n_samples = round(positive(duration, "duration") / T)
    if walker is not None and len(walker.plan) < n_samples:
        raise InvalidParameter(
            f"the walker's plan has {len(walker.plan)} samples, the run {n_samples}: "
            "build the walking compensator from the trajectory that is played"
        )
    n = robot.n_joints
    q_ref = _reference(q_t, n_samples, n, "q_t")
    v_ref = _reference(np.zeros(n) if v_t is None else v_t, n_samples, n, "v_t")
    frames = tuple(frames)
    labels = controller.labels if controller is not None else ()
    servo = plant.actuation == "position"
    if servo:
        if pd.compensation != "none":
            raise InvalidParameter(
                "gravity compensation (eq. 11) is for actuation='torque'; the position servos of "
                "this plant take joint set points only"
            )
        plant.set_servo_gains(pd.K_P, pd.K_D)
    q_log = np.empty((n_samples, n))
    qd_log = np.empty((n_samples, n))
    v_log = np.empty((n_samples, n))
    vd_log = np.empty((n_samples, n))
    err_log = np.empty((n_samples, len(labels)))
    cond_log = np.full(n_samples, np.nan)
    norm_log = np.zeros(n_samples)
    frame_log = np.empty((n_samples, len(frames), 3))
    configurations = np.empty((n_samples, robot.nq))
    contact_log = np.full((n_samples, 4), np.nan)
    com_log = np.full((n_samples, 3), np.nan)
    strikes = np.zeros(n_samples)
    walk_log = np.full((n_samples, len(_WALK_COLUMNS)), np.nan)
    time = np.empty(n_samples)
    done = n_samples
    for k in range(n_samples):
        q_a, v_a = plant.state()
        time[k] = plant.time
        q_log[k] = q_a[robot.idx_q]
        v_log[k] = v_a[robot.idx_v]
        configurations[k] = q_a
        for i, frame in enumerate(frames):
            frame_log[k, i] = plant.site_position(frame)
        if contacts:
            contact_log[k] = _contact_row(plant)
            strikes[k] = plant.feet_touch()
        if robot.floating_base:
            com_log[k] = plant.centre_of_mass()
        if before_step is not None:
            before_step(k)
        if walker is not None and sensors is not None:  # sensors come with a walker
            step = walker.step(k, q_t=q_ref[k], v_t=v_ref[k], measurement=sensors.read())
            q_d, v_d, correction = step.q_d, step.v_d, step.correction
            err_log[k] = correction.x_err
            cond_log[k] = correction.condition
            norm_log[k] = correction.qdot_c_norm
            walk_log[k] = _walk_row(step)
        elif compensator is not None:
            correction = compensator.step(q_t=q_ref[k], v_t=v_ref[k], q_a=q_a, v_a=v_a)
            q_d, v_d = correction.q_d, correction.v_d
            err_log[k] = correction.x_err
            cond_log[k] = correction.condition
            norm_log[k] = correction.qdot_c_norm
        else:
            q_d, v_d = q_ref[k], v_ref[k]
        qd_log[k] = q_d
        vd_log[k] = v_d
        if servo:
            plant.command(q_d, v_d)
            plant.advance(substeps)
        else:
            for _ in range(substeps):
                q_j, v_j = plant.joint_state()
                plant.step(pd.torque(q_d, v_d, q_j, v_j, q_full=q_a if robot.floating_base else None))
        if on_sample is not None:
            on_sample(k + 1, n_samples)
        if stop is not None and stop(plant):
            done = k + 1
            break
    columns: dict[str, NDArray[np.float64]] = {"t": time}
    for j, name in enumerate(robot.joint_names):
        columns[name] = q_log[:, j]
    for j, name in enumerate(robot.joint_names):
        columns[f"{name}_d"] = qd_log[:, j]
    for suffix, values in (("dot", v_log), ("dot_d", vd_log), ("dot_t", v_ref)):
        for j, name in enumerate(robot.joint_names):
            columns[f"{name}_{suffix}"] = values[:, j]
    if robot.floating_base:
        for a, axis in enumerate("xyz"):
            columns[f"base_{axis}"] = configurations[:, a]
    for i, frame in enumerate(frames):
        for a, axis in enumerate("xyz"):
            columns[f"{frame}_{axis}"] = frame_log[:, i, a]
    if contacts:
        for i, name in enumerate(("zmp_x", "zmp_y", "zmp_margin", "contact_force")):
            columns[name] = contact_log[:, i]
        columns["feet_touch"] = strikes
    if robot.floating_base:
        for a, axis in enumerate("xyz"):
            columns[f"com_{axis}"] = com_log[:, a]
    if walker is not None:
        for i, name in enumerate(_WALK_COLUMNS):
            columns[name] = walk_log[:, i]
    for i, label in enumerate(labels):
        columns[f"err_{label}"] = err_log[:, i]
    if controller is not None:
        columns["condition"] = cond_log
        columns["qdot_c_norm"] = norm_log
    return SimulationLog({name: values[:done] for name, values in columns.items()}, configurations[:done])


def _contact_row(plant: MujocoPlant) -> tuple[float, float, float, float]:
    """ZMP (centre of pressure), its margin in the soles' polygon, and the normal force."""
    contact = plant.ground_contact()
    if not contact.soles:
        return (*contact.cop, -np.inf, contact.force)
    robot = plant.robot
    soles = [plant.site_placement(robot.frames[role]) for role in sorted(contact.soles)]
    return (*contact.cop, support_margin(robot, soles, contact.cop), contact.force)


def _walk_row(step: WalkCorrection) -> list[float]:
    """The `_WALK_COLUMNS` of one `jacomp.walking.WalkCorrection`."""
    reference, state = step.reference, step.state
    return [
        float(step.support),
        *step.com_plan,
        *state.com[:2],
        *reference.com,
        *step.zmp_plan,
        *state.zmp,
        *reference.zmp_command,
        *step.dcm,
        *step.dcm_plan,
        *reference.offset,
        *state.q[:3],
        *step.swing_offset,
    ]
