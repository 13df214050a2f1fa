"""The three Scara experiments of Sec. III (Figs. 3 and 4), on the built-in model scara4.

``foot-out``: the foot moves 0.2 m outward (+x). ``hip-shift``: the hip moves 0.2 m toward
the stance foot (-x), and the foot follows unintentionally. ``hip-shift-hold-foot``: the hip
moves 0.1 m toward the stance foot while the concatenated Jacobian J_foot,hip holds the foot.
The reference is q_t = q0, q̇_t = 0 (the robot stands still), as in the paper.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal, get_args

import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from .._validation import MAX_PERIOD, positive
from ..analysis.lyapunov import lyapunov_series
from ..atomic import save_figure
from ..compensator import DEFAULT_T, Compensator
from ..errors import InvalidBracket, InvalidParameter, JacompError, ShapeMismatch
from ..inverses import DEFAULT_K, SRInverse
from ..limiter import LyapunovLimiter
from ..models import Robot, load_robot
from ..sim import (
    DEFAULT_K_D,
    DEFAULT_K_P,
    DEFAULT_TIMESTEP,
    JointPD,
    ModelErrors,
    MujocoPlant,
    SimulationLog,
    simulate,
)
from ..sim.loop import write_columns
from ..tasks import DEFAULT_GAIN_D, DEFAULT_GAIN_P, Constraint, FrameTask

__all__ = [
    "EXPERIMENTS",
    "Experiment",
    "Plane",
    "ScaraLog",
    "ScaraResult",
    "ScaraSettings",
    "oscillation_onset",
    "plot_experiment",
    "plot_posture",
    "run_experiment",
]

Experiment = Literal["foot-out", "hip-shift", "hip-shift-hold-foot"]
"""The three Scara experiments of Sec. III (Figs. 3 and 4)."""
Plane = Literal["horizontal", "vertical"]
"""scara4's plane of motion: horizontal (x, y) or vertical (x, z), where gravity acts."""
EXPERIMENTS: tuple[Experiment, ...] = get_args(Experiment)
"""Every `Experiment`, in the paper's order."""

TOLERANCE = 1e-3
"""Settling band in metres: an experiment has settled once its task error stays below 1 mm."""

_SHIFTS: dict[Experiment, tuple[str, float, bool]] = {
    # experiment: (task frame, shift along x in metres, hold the foot)
    "foot-out": ("foot", +0.2, False),
    "hip-shift": ("hip", -0.2, False),
    "hip-shift-hold-foot": ("hip", -0.1, True),
}


MAX_EXPERIMENT_SAMPLES = 1_000_000
"""Most compensator samples of one experiment (an hour at 4 ms)."""


@dataclass(frozen=True)
class ScaraSettings:
    """Gains and timing of the experiments; the defaults are jacomp's documented defaults."""

    K_P: float = DEFAULT_K_P
    K_D: float = DEFAULT_K_D
    gain_p: float = DEFAULT_GAIN_P
    gain_d: float = DEFAULT_GAIN_D
    T: float = DEFAULT_T
    k: float = DEFAULT_K
    timestep: float = DEFAULT_TIMESTEP
    duration: float = 3.0
    plane: Plane = "horizontal"
    mass_scale: float = 1.0
    """Mass (and inertia) factor of the plant's links only: a modelling error."""
    gravity_compensation: bool | None = None
    """Add g(q) to the PD (eq. 11); by default on in the vertical plane, where gravity acts."""
    limiter: bool = False
    """Scale q̇_c with the Lyapunov limiter of Sec. IV-B (`jacomp.limiter.LyapunovLimiter`)."""

    def __post_init__(self) -> None:
        T = positive(self.T, "T (s)", high=MAX_PERIOD)
        duration = positive(self.duration, "duration (s)")
        if duration < 2 * T:
            raise InvalidParameter(
                f"duration {duration:g} s is shorter than two samples of T = {T:g} s: the experiment "
                f"needs at least two compensator samples (raise --duration or lower --T)"
            )
        if duration / T > MAX_EXPERIMENT_SAMPLES:
            raise InvalidParameter(
                f"duration {duration:g} s at T = {T:g} s is {duration / T:.3g} samples, more than "
                f"{MAX_EXPERIMENT_SAMPLES}; shorten --duration"
            )


@dataclass(frozen=True, eq=False)
class ScaraLog:
    """An experiment's samples in plane coordinates (x, y, or x, z when mounted vertically)."""

    t: NDArray[np.float64]
    """Sample times (N,), s."""
    q: NDArray[np.float64]
    """Measured joint positions q1..q4 (N, 4), rad."""
    hip: NDArray[np.float64]
    """Hip position (N, 2), m."""
    foot: NDArray[np.float64]
    """Foot position (N, 2), m."""
    error_labels: tuple[str, ...]
    """Names of the task error rows in plane coordinates, e.g. ``("foot_x", "foot_y")``."""
    x_err: NDArray[np.float64]
    """Task errors Δx_c (N, m_t), m."""
    condition: NDArray[np.float64]
    """Estimated condition number of the stacked Jacobian (N,)."""
    v_c_norm: NDArray[np.float64]
    """‖q̇_c‖ (N,), rad/s."""
    V: NDArray[np.float64]
    """The Lyapunov function of eq. (8) (N,), J."""
    V_dot: NDArray[np.float64]
    """V̇ for the PD law (N,), W."""
    V_dot_measured: NDArray[np.float64]
    """V̇ from the samples of V (N,), W."""
    bound_violations: NDArray[np.float64]
    """Number of joints breaking the bound (14) (N,)."""

    def __len__(self) -> int:
        return len(self.t)

    def columns(self) -> dict[str, NDArray[np.float64]]:
        """The CSV columns: t, q1..q4, hip_x, hip_y, foot_x, foot_y, err_*, condition, v_c_norm,
        V, V_dot, V_dot_measured, bound_violations."""
        columns = {"t": self.t, **{f"q{i + 1}": self.q[:, i] for i in range(self.q.shape[1])}}
        for frame, positions in (("hip", self.hip), ("foot", self.foot)):
            columns.update({f"{frame}_{axis}": positions[:, a] for a, axis in enumerate("xy")})
        columns.update({f"err_{label}": self.x_err[:, i] for i, label in enumerate(self.error_labels)})
        return columns | {
            "condition": self.condition,
            "v_c_norm": self.v_c_norm,
            "V": self.V,
            "V_dot": self.V_dot,
            "V_dot_measured": self.V_dot_measured,
            "bound_violations": self.bound_violations,
        }

    def write_csv(self, path: str | Path) -> Path:
        """Write the log as CSV with a header row (the names of `columns`)."""
        return write_columns(path, self.columns())


@dataclass
class ScaraResult:
    """An experiment's log in plane coordinates with its summary figures."""

    experiment: Experiment
    settings: ScaraSettings
    robot: Robot
    log: ScaraLog
    target: NDArray[np.float64]
    """Target of the moved point (hip or foot) in plane coordinates (2,)."""
    foot_start: NDArray[np.float64]
    q_final: NDArray[np.float64] = field(repr=False)

    @property
    def task_error(self) -> NDArray[np.float64]:
        """‖Δx_c‖ per sample, metres."""
        return np.linalg.norm(self.log.x_err, axis=1)

    @property
    def settling_time(self) -> float:
        """First time after which the task error stays below 1 mm (inf if it never does)."""
        outside = np.flatnonzero(self.task_error >= TOLERANCE)
        if outside.size == 0:
            return 0.0
        if outside[-1] + 1 >= len(self.log):
            return float("inf")
        return float(self.log.t[outside[-1] + 1])

    @property
    def foot_drift(self) -> NDArray[np.float64]:
        """Distance of the foot from its start per sample, metres."""
        return np.linalg.norm(self.log.foot - self.foot_start, axis=1)


def _plane_axes(plane: Plane) -> tuple[str, tuple[int, int]]:
    """Task axes and world indices of the plane of motion: (x, y) or, mounted vertically, (x, z)."""
    if plane == "horizontal":
        return "xy", (0, 1)
    if plane == "vertical":
        return "xz", (0, 2)
    raise InvalidParameter(f"plane must be one of {', '.join(get_args(Plane))}, got {plane!r}")


def run_experiment(experiment: Experiment, settings: ScaraSettings = ScaraSettings()) -> ScaraResult:
    """Simulate one experiment in MuJoCo under PD control with Jacobi Compensation."""
    if experiment not in _SHIFTS:
        raise InvalidParameter(f"unknown experiment {experiment!r}; choose one of {', '.join(EXPERIMENTS)}")
    axes, idx = _plane_axes(settings.plane)
    robot = load_robot("scara4", mount=settings.plane)
    frame, shift, hold_foot = _SHIFTS[experiment]
    task = FrameTask(robot, frame, axes=axes, gain_p=settings.gain_p, gain_d=settings.gain_d)
    start = robot.frame_placement(robot.q0, frame).translation[list(idx)]
    target = start + np.array([shift, 0.0])
    task.set_target(target)
    constraints = [Constraint(FrameTask(robot, "foot", axes=axes))] if hold_foot else []
    limiter = LyapunovLimiter(settings.K_P, settings.K_D) if settings.limiter else None
    compensator = Compensator(
        robot, [task], constraints, T=settings.T, inverse=SRInverse(k=settings.k), limiter=limiter
    )
    pd = JointPD(
        robot,
        K_P=settings.K_P,
        K_D=settings.K_D,
        compensation="gravity" if _gravity_compensated(settings) else "none",
    )
    plant = MujocoPlant(
        robot,
        timestep=settings.timestep,
        errors=ModelErrors(mass_scale=settings.mass_scale),
        sites=["hip", "foot"],
    )
    raw = simulate(plant, pd, compensator, q_t=robot.q0, duration=settings.duration, frames=["hip", "foot"])
    log = _plane_log(raw, robot, compensator, idx, settings)
    foot_start = robot.frame_placement(robot.q0, "foot").translation[list(idx)]
    q_final = robot.configuration(log.q[-1])
    return ScaraResult(experiment, settings, robot, log, target, foot_start, q_final)


def _gravity_compensated(settings: ScaraSettings) -> bool:
    if settings.gravity_compensation is None:
        return settings.plane == "vertical"
    return settings.gravity_compensation


def _plane_log(
    raw: SimulationLog, robot: Robot, compensator: Compensator, idx: tuple[int, int], settings: ScaraSettings
) -> ScaraLog:
    """The experiment's log in plane coordinates, with the Lyapunov function V (eq. 8), V̇ for the
    PD law and measured, and the number of joints breaking the bound (14)."""
    if raw.x_err is None or raw.condition is None or raw.v_c_norm is None:
        raise ShapeMismatch("the Scara log needs a compensated run")
    plane_name = {"xyz"[world]: name for name, world in zip("xy", idx)}
    labels = []
    for label in compensator.labels:
        frame, axis = label.rsplit("_", 1)
        labels.append(f"{frame}_{plane_name[axis]}")
    energy = lyapunov_series(robot, raw, K_P=settings.K_P, K_D=settings.K_D, form="pd")
    return ScaraLog(
        t=raw.t,
        q=raw.q_a,
        hip=raw.frames["hip"][:, list(idx)],
        foot=raw.frames["foot"][:, list(idx)],
        error_labels=tuple(labels),
        x_err=raw.x_err,
        condition=raw.condition,
        v_c_norm=raw.v_c_norm,
        V=energy.V,
        V_dot=energy.V_dot,
        V_dot_measured=energy.V_dot_measured,
        bound_violations=energy.violated.sum(axis=1).astype(float),
    )


def _chain_points(robot: Robot, q: NDArray[np.float64], idx: tuple[int, int]) -> NDArray[np.float64]:
    """The four joints (joint 1 at the stance foot) and the foot in plane coordinates (5, 2)."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    points = [data.oMi[j].translation for j in range(1, robot.model.njoints)]
    points.append(data.oMf[robot.frame_id("foot")].translation)
    return np.array(points)[:, list(idx)]


def _draw_posture(
    ax: Axes,
    robot: Robot,
    q: NDArray[np.float64],
    idx: tuple[int, int],
    *,
    style: str,
    color: str,
    label: str,
) -> None:
    points = _chain_points(robot, q, idx)
    ax.plot(points[:, 0], points[:, 1], style, color=color, lw=2.5, marker="o", ms=5, label=label)
    hip = robot.frame_placement(q, "hip").translation[list(idx)]
    ax.plot(*hip, marker="s", color=color, ms=8)


def plot_posture(path: str | Path, *, plane: Plane = "horizontal") -> Path:
    """Picture of scara4's initial configuration q0 with joint and frame names (README)."""
    _, idx = _plane_axes(plane)
    robot = load_robot("scara4", mount=plane)
    fig = Figure(figsize=(5.5, 4.2), layout="constrained")
    ax = fig.add_subplot()
    _draw_posture(ax, robot, robot.q0, idx, style="-", color="tab:blue", label="q0")
    points = _chain_points(robot, robot.q0, idx)
    names = [
        "joint 1: stance ankle\n(stance foot, base)",
        "joint 2: stance hip",
        "joint 3: swing hip",
        "joint 4: swing ankle",
        "foot",
    ]
    offsets = [(0.06, -0.2), (-0.3, 0.1), (0.05, 0.1), (0.06, 0.08), (-0.1, 0.08)]
    for (x, y), name, (dx, dy) in zip(points, names, offsets):
        ax.annotate(name, (x, y), (x + dx, y + dy), fontsize=8)
    hip = robot.frame_placement(robot.q0, "hip").translation[list(idx)]
    ax.annotate("hip (middle of link 2)", hip, (hip[0] - 0.1, hip[1] - 0.15), fontsize=8)
    q_deg = ", ".join(f"{np.degrees(a):+.0f}°" for a in robot.q0)
    ax.set_title(f"scara4 initial configuration q0 = ({q_deg})", fontsize=9)
    _plane_labels(ax, plane)
    ax.set_aspect("equal")
    ax.set_xlim(-0.4, 2.5)
    ax.set_ylim(-0.4, 1.5)
    ax.grid(alpha=0.3)
    path = Path(path)
    save_figure(fig, path, dpi=120)
    return path


def _plane_labels(ax: Axes, plane: Plane) -> None:
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]" if plane == "horizontal" else "z [m] (up)")


def plot_experiment(result: ScaraResult, path: str | Path) -> Path:
    """Figure like Figs. 3/4: initial and final posture, and hip/foot trajectories over time."""
    _, idx = _plane_axes(result.settings.plane)
    robot, log = result.robot, result.log
    fig = Figure(figsize=(11, 4.4), layout="constrained")
    ax_pose, ax_x, ax_y = fig.subplot_mosaic([["pose", "x"], ["pose", "y"]], width_ratios=[1, 1.2]).values()
    _draw_posture(ax_pose, robot, robot.q0, idx, style="-", color="0.55", label="initial")
    _draw_posture(ax_pose, robot, result.q_final, idx, style="--", color="tab:red", label="final")
    for frame, color in (("hip", "tab:green"), ("foot", "tab:purple")):
        points = getattr(log, frame)
        ax_pose.plot(points[:, 0], points[:, 1], color=color, lw=1, label=f"{frame} path")
    ax_pose.plot(*result.target, "x", color="k", ms=9, mew=2, label="target")
    ax_pose.set_aspect("equal")
    ax_pose.grid(alpha=0.3)
    _plane_labels(ax_pose, result.settings.plane)
    ax_pose.legend(fontsize=7, loc="center right")
    t = log.t
    moved = _SHIFTS[result.experiment][0]
    starts = {"hip": log.hip[0], "foot": log.foot[0]}
    for ax, axis in ((ax_x, "x"), (ax_y, "y")):
        i = "xy".index(axis)
        for frame, color in (("hip", "tab:green"), ("foot", "tab:purple")):
            ax.plot(t, 100 * (getattr(log, frame)[:, i] - starts[frame][i]), color=color, label=f"{frame}")
        target = 100 * (result.target[i] - starts[moved][i])
        ax.axhline(target, color="k", ls=":", lw=1, label=f"{moved} target")
        plane_axis = axis if axis == "x" or result.settings.plane == "horizontal" else "z"
        ax.set_ylabel(f"Δ{plane_axis} from start [cm]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3, loc="best")
    ax_y.set_xlabel("t [s]")
    s = result.settings
    fig.suptitle(
        f"scara4 {result.experiment}: settled to 1 mm at {result.settling_time:.2f} s, final error "
        f"{result.task_error[-1] * 1e3:.3f} mm, foot drift max {result.foot_drift.max() * 1e3:.1f} mm "
        f"(Γ_P={s.gain_p:g}, Γ_D={s.gain_d:g}, K_P={s.K_P:g}, K_D={s.K_D:g}, "
        f"T={s.T * 1e3:g} ms, k={s.k:g})",
        fontsize=9,
    )
    path = Path(path)
    save_figure(fig, path, dpi=110)
    return path


def oscillation_growth(experiment: Experiment, settings: ScaraSettings, *, window: float = 1.0) -> float:
    """Peak task error in the last ``window`` s over the peak in the window after the first second.

    Below 1 the oscillation decays (stable); at or above 1 it persists or grows.
    """
    try:
        result = run_experiment(experiment, settings)
    except JacompError:  # divergence ends in a non-finite or singular step
        return float("inf")
    t, error = result.log.t, result.task_error
    early = error[(t >= 1.0) & (t < 1.0 + window)].max()
    late = error[t >= t[-1] - window].max()
    return float(late / early) if early > 0 else 0.0


def oscillation_onset(
    experiment: Experiment = "foot-out",
    settings: ScaraSettings = ScaraSettings(duration=8.0),
    *,
    low: float = 1.0,
    high: float = 60.0,
    tolerance: float = 0.1,
) -> float:
    """The Γ_P (1/s) at which the closed loop starts to oscillate without decay, by bisection.

    Sec. IV's warning in numbers: the outer loop must stay below the PD loop's bandwidth.
    """
    growth = lambda gain_p: oscillation_growth(experiment, replace(settings, gain_p=gain_p))  # noqa: E731
    if growth(low) >= 1.0 or growth(high) < 1.0:
        raise InvalidBracket(f"no oscillation onset between Γ_P = {low} and {high}")
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if growth(middle) < 1.0 else (low, middle)
    return 0.5 * (low + high)
