"""The closed loop of Fig. 5: compensator at period T, joint PD and physics at the plant's rate."""

from __future__ import annotations

import csv
import itertools
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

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

__all__ = ["ContactLog", "SimulationLog", "WalkLog", "simulate", "write_columns"]


class ContactLog(NamedTuple):
    """The floor's contact per sample (``simulate(..., contacts=True)``)."""

    zmp: NDArray[np.float64]
    """Centre of pressure on the floor (the ZMP on flat ground) (N, 2), m; NaN without contact."""
    zmp_margin: NDArray[np.float64]
    """Its signed distance to the edges of the polygon of the soles in contact (N,), m."""
    force: NDArray[np.float64]
    """Normal contact force (N,), N."""
    feet_touch: NDArray[np.float64]
    """1 while one sole strikes the other, else 0 (N,)."""


class WalkLog(NamedTuple):
    """The walking compensator's plan, estimate and reference per sample, in the estimate's world
    frame: (N, 2) each in m, but ``support`` (N,) (0 left, 1 right), ``base_est`` (N, 3) and
    ``plan_sample`` (N,), the plan's sample each command follows."""

    support: NDArray[np.float64]
    com_plan: NDArray[np.float64]
    com_est: NDArray[np.float64]
    com_ref: NDArray[np.float64]
    zmp_plan: NDArray[np.float64]
    zmp_meas: NDArray[np.float64]
    zmp_cmd: NDArray[np.float64]
    dcm: NDArray[np.float64]
    dcm_plan: NDArray[np.float64]
    offset: NDArray[np.float64]
    base_est: NDArray[np.float64]
    swing_offset: NDArray[np.float64]
    plan_sample: NDArray[np.float64]


_WALK_WIDTHS = tuple(
    3 if name == "base_est" else 1 if name in ("support", "plan_sample") else 2 for name in WalkLog._fields
)


@dataclass(frozen=True, eq=False)
class SimulationLog:
    """One row per compensator sample, as typed arrays; `columns` names them for the CSV file.

    Joint arrays (N, n) follow ``joint_names``; task errors (N, m_t) follow ``labels``.
    """

    joint_names: tuple[str, ...]
    t: NDArray[np.float64]
    """Sample times (N,), s."""
    q_a: NDArray[np.float64]
    """Measured joint positions (N, n), rad."""
    q_d: NDArray[np.float64]
    """Commanded joint positions q_d (N, n), rad."""
    v_a: NDArray[np.float64]
    """Measured joint velocities q̇_a (N, n), rad/s."""
    v_d: NDArray[np.float64]
    """Commanded joint velocities q̇_d (N, n), rad/s."""
    v_t: NDArray[np.float64]
    """Reference joint velocities q̇_t (N, n), rad/s: q̇_c = q̇_d - q̇_t."""
    configurations: NDArray[np.float64]
    """Measured configurations (N, nq), Pinocchio's layout (for rendering; not in the CSV)."""
    frames: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    """World positions (N, 3), m, of the logged plant sites by frame name."""
    base: NDArray[np.float64] | None = None
    """Base position (N, 3), m (floating base)."""
    com: NDArray[np.float64] | None = None
    """The plant's true centre of mass (N, 3), m (floating base)."""
    contact: ContactLog | None = None
    walk: WalkLog | None = None
    labels: tuple[str, ...] = ()
    """Names of the task rows of ``x_err``."""
    x_err: NDArray[np.float64] | None = None
    """Task errors Δx_c (N, m_t) (with a compensator)."""
    condition: NDArray[np.float64] | None = None
    """Estimated condition number of the stacked Jacobian (N,) (with a compensator)."""
    v_c_norm: NDArray[np.float64] | None = None
    """‖q̇_c‖ (N,), rad/s (with a compensator)."""

    def __len__(self) -> int:
        return len(self.t)

    def columns(self) -> dict[str, NDArray[np.float64]]:
        """The CSV columns by name: ``t``; per joint ``<joint>`` (q_a), ``<joint>_d``, ``<joint>_dot``
        (q̇_a), ``<joint>_dot_d``, ``<joint>_dot_t``; ``base_*``, ``<frame>_*``, ``zmp_x``, ``zmp_y``,
        ``zmp_margin``, ``contact_force``, ``feet_touch``, ``com_*``, the walk's columns (``support``,
        ``com_plan_x``, ...), ``err_<label>``, ``condition``, ``v_c_norm``."""
        columns: dict[str, NDArray[np.float64]] = {"t": self.t}
        for values, suffix in (
            (self.q_a, ""),
            (self.q_d, "_d"),
            (self.v_a, "_dot"),
            (self.v_d, "_dot_d"),
            (self.v_t, "_dot_t"),
        ):
            for j, name in enumerate(self.joint_names):
                columns[f"{name}{suffix}"] = values[:, j]
        if self.base is not None:
            columns.update(_axes("base", self.base))
        for frame, positions in self.frames.items():
            columns.update(_axes(frame, positions))
        if self.contact is not None:
            zmp, margin, force, touch = self.contact
            columns.update(_axes("zmp", zmp))
            columns.update(zmp_margin=margin, contact_force=force, feet_touch=touch)
        if self.com is not None:
            columns.update(_axes("com", self.com))
        if self.walk is not None:
            for name, values in self.walk._asdict().items():
                columns.update({name: values} if values.ndim == 1 else _axes(name, values))
        if self.x_err is not None:
            columns.update({f"err_{label}": self.x_err[:, i] for i, label in enumerate(self.labels)})
        if self.condition is not None and self.v_c_norm is not None:
            columns.update(condition=self.condition, v_c_norm=self.v_c_norm)
        return columns

    def write_csv(self, path: str | Path) -> Path:
        """Write the log as CSV with a header row (the names of `columns`)."""
        return write_columns(path, self.columns())


def _axes(name: str, values: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """``<name>_x``, ``_y`` (, ``_z``) columns of an (N, 2) or (N, 3) array."""
    return {f"{name}_{axis}": values[:, a] for a, axis in enumerate("xyz"[: values.shape[1]])}


def write_columns(path: str | Path, columns: Mapping[str, NDArray[np.float64]]) -> Path:
    """Write named columns (N,) each as CSV with a header row, atomically."""
    path = Path(path)
    names = list(columns)
    matrix = np.column_stack(list(columns.values()))
    state = [j for j, name in enumerate(names) if not name.startswith(_UNDEFINED_WITHOUT_CONTACT)]
    if not np.isfinite(matrix[:, state]).all():  # a diverged run is said, not written as NaN
        row, k = (int(i) for i in np.argwhere(~np.isfinite(matrix[:, state]))[0])
        column = state[k]
        t = columns["t"][row] if "t" in columns else row
        raise NonFiniteValue(
            f"the log is not written: {names[column]} is {matrix[row, column]} at t = {t:g} s; the "
            f"simulation diverged (plant masses far from the model's, or gains too high?)"
        )
    with replacing(path) as temporary, temporary.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        writer.writerows(matrix.tolist())
    return path


_UNDEFINED_WITHOUT_CONTACT = ("zmp",)
"""Log columns that are NaN by definition while no sole touches the ground (the centre of
pressure and its margin); every other column must be finite for the log to be written."""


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
    return np.ascontiguousarray(array)  # each sample's row in contiguous memory: no copy per step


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
    T: float | None = None,
) -> SimulationLog:
    """Run the loop from the plant's current state for ``duration`` seconds.

    ``T`` is the sample period of the reference q_t (s); it must be the controller's T when
    there is one, and is the loop's period without (default `DEFAULT_T`).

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
    ``base_est_*``, ``swing_offset_*`` (m) and ``plan_sample``, with its task errors, ``condition`` and
    ``v_c_norm``.
    """
    robot = plant.robot
    if walker is not None and compensator is not None:
        raise InvalidParameter("give a compensator or a walker, not both")
    if walker is not None:
        walker.reset()
        sensors = Sensors(plant, T=walker.T) if sensors is None else sensors
        sensors.reset()
    controller = walker if walker is not None else compensator
    if controller is not None:
        if T is not None and abs(T - controller.T) > 1e-9 * controller.T:
            raise InvalidParameter(
                f"the reference's sample period {T * 1e3:g} ms differs from the compensator's period "
                f"T = {controller.T * 1e3:g} ms; resample the trajectory to {controller.T:g} s first "
                "(Trajectory.resample)"
            )
        T = controller.T
    elif T is None:
        T = DEFAULT_T
    substeps = round(T / plant.timestep)
    if substeps < 1 or abs(substeps * plant.timestep - T) > 1e-9:
        raise InvalidParameter(
            f"the sample period T = {T} s must be a multiple of the plant timestep {plant.timestep} s"
        )
    n_samples = round(positive(duration, "duration") / T)
    if n_samples < 1:
        raise InvalidParameter(f"duration {duration} s holds no sample of period T = {T} s: give at least T")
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
    walk_log = np.full((n_samples, sum(_WALK_WIDTHS)), np.nan)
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
            norm_log[k] = correction.v_c_norm
            walk_log[k] = _walk_row(step)
        elif compensator is not None:
            try:
                correction = compensator.step(q_t=q_ref[k], v_t=v_ref[k], q_a=q_a, v_a=v_a)
            except (InvalidParameter, NonFiniteValue) as exc:
                if not str(exc).startswith(("q_a", "v_a")):
                    raise
                raise NonFiniteValue(  # the plant's state, not an input of the user's, left the range
                    f"the simulation diverged at t = {k * T:g} s ({exc}); the plant is too far from "
                    f"the model (mass scale {plant.errors.mass_scale:g}) or the gains too high"
                ) from None
            q_d, v_d = correction.q_d, correction.v_d
            err_log[k] = correction.x_err
            cond_log[k] = correction.condition
            norm_log[k] = correction.v_c_norm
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
    cut = slice(0, done)
    contact = None
    if contacts:
        contact = ContactLog(contact_log[cut, :2], contact_log[cut, 2], contact_log[cut, 3], strikes[cut])
    walk = None
    if walker is not None:
        bounds = np.cumsum([0, *_WALK_WIDTHS])
        parts = [walk_log[cut, a:b] for a, b in itertools.pairwise(bounds)]
        walk = WalkLog(*(part[:, 0] if part.shape[1] == 1 else part for part in parts))
    compensated = controller is not None
    return SimulationLog(
        joint_names=robot.joint_names,
        t=time[cut],
        q_a=q_log[cut],
        q_d=qd_log[cut],
        v_a=v_log[cut],
        v_d=vd_log[cut],
        v_t=np.array(v_ref[cut]),
        configurations=configurations[cut],
        frames={frame: frame_log[cut, i] for i, frame in enumerate(frames)},
        base=configurations[cut, :3] if robot.floating_base else None,
        com=com_log[cut] if robot.floating_base else None,
        contact=contact,
        walk=walk,
        labels=labels,
        x_err=err_log[cut] if compensated else None,
        condition=cond_log[cut] if compensated else None,
        v_c_norm=norm_log[cut] if compensated else None,
    )


def _contact_row(plant: MujocoPlant) -> tuple[float, float, float, float]:
    """ZMP (centre of pressure), its margin in the soles' polygon, and the normal force."""
    contact = plant.ground_contact()
    x, y = float(contact.cop[0]), float(contact.cop[1])
    if not contact.soles:
        return (x, y, -np.inf, contact.force)
    robot = plant.robot
    soles = [plant.site_placement(robot.frames[role]) for role in sorted(contact.soles)]
    return (x, y, support_margin(robot, soles, contact.cop), contact.force)


def _walk_row(step: WalkCorrection) -> list[float]:
    """The `WalkLog` row of one `jacomp.walking.WalkCorrection`."""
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
        float(step.plan_sample),
    ]
