"""Feedback laws for the CoM correction ẋ_c of a walking robot, chosen by name.

Each law turns the plan and the estimated state into the CoM reference (position and
velocity, world frame, gravity-aligned) that the compensator's CoM task tracks with
ẋ_c = Γ_P Δx + Γ_D Δẋ (Sec. II). All references are relative to the *measured* stance sole:
the plan's CoM, ZMP and DCM are carried from the planned stance sole onto the estimated one
(position and heading), so that a drift of the whole robot is not corrected by leaning.

- ``com``: the paper's law on the CoM alone (Sec. II): the plan's CoM relative to the stance
  sole. With the IMU's attitude it shifts the CoM forward uphill on a slope (Sec. II's example)
  and removes the servos' sag and the encoders' offsets as far as the kinematics see them.
- ``zmp``: ``com`` plus ZMP feedback through the CoG (Sec. II, after Sugihara, Nakamura and
  Inoue, ICRA 2002): the reference CoG velocity gets ẋ_o = Γ_Z (p_ref - p_meas), the error
  between the planned ZMP and the ZMP the sole F/T sensors measure. Integrated, this is an
  offset o that moves the CoM reference until the measured ZMP follows the plan on average;
  it cancels what the kinematics cannot see (mass errors, payloads). |o| is bounded.
- ``dcm``: ``zmp`` plus divergent-component-of-motion feedback (Englsberger, Ott and
  Albu-Schäffer, IEEE T-RO 2015; Kajita et al., IROS 2010): ξ = c + ċ/ω, the commanded ZMP
  p_c = p_ref + (1 + k_ξ/ω)(ξ - ξ_ref), clipped to the support polygon, and the CoM reference
  accelerated as the linear inverted pendulum with that ZMP would be,
  δc̈ = ω² (δc - (p_c - p_ref)) relative to the plan, with δ kept bounded by a leak.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple, get_args

import numpy as np
from numpy.typing import NDArray

from .._validation import non_negative, positive
from ..errors import InvalidParameter

__all__ = ["FEEDBACKS", "Feedback", "FeedbackGains", "FeedbackLaw", "Reference"]

Feedback = Literal["com", "zmp", "dcm"]
FEEDBACKS: tuple[str, ...] = get_args(Feedback)


@dataclass(frozen=True)
class FeedbackGains:
    """Gains of the walking feedback (units in each field); defaults from the robot description."""

    gain_p: float = 1.0
    """Γ_P of the CoM task, 1/s."""
    gain_d: float = 0.0
    """Γ_D of the CoM task, dimensionless."""
    gain_zmp: float = 0.5
    """Γ_Z of the ZMP law, 1/s: the rate at which the offset follows the ZMP error."""
    gain_dcm: float = 2.0
    """k_ξ of the DCM law, 1/s."""
    offset_limit: float = 0.03
    """Largest CoM offset of the ZMP and DCM laws, m."""
    posture_gain: float = 0.5
    """Rate at which Δq returns to zero in the null space of the stack, 1/s."""

    def __post_init__(self) -> None:
        positive(self.gain_p, "gain_p (Gamma_P, 1/s)")
        for name in ("gain_d", "gain_zmp", "gain_dcm", "offset_limit", "posture_gain"):
            non_negative(getattr(self, name), name)


class Reference(NamedTuple):
    """The CoM reference for one sample and what the law computed on the way (world frame)."""

    com: NDArray[np.float64]
    """CoM position reference (2,), m."""
    com_velocity: NDArray[np.float64]
    """CoM velocity reference (2,), m/s."""
    zmp_command: NDArray[np.float64]
    """The ZMP the law asks for (2,), m (the plan's for ``com`` and ``zmp``)."""
    offset: NDArray[np.float64]
    """The law's shift of the CoM reference from the plan (2,), m."""


class FeedbackLaw:
    """One of `FEEDBACKS`, with its internal state (the ZMP offset, the DCM law's pendulum)."""

    def __init__(self, feedback: Feedback, gains: FeedbackGains, *, omega: float, T: float) -> None:
        if feedback not in FEEDBACKS:
            raise InvalidParameter(f"feedback must be one of {', '.join(FEEDBACKS)}, got {feedback!r}")
        self.feedback, self.gains = feedback, gains
        self.omega, self.T = positive(omega, "omega"), positive(T, "T")
        self._offset = np.zeros(2)
        self._shift = np.zeros(2)  # δc of the DCM law
        self._shift_velocity = np.zeros(2)

    def reset(self) -> None:
        self._offset[:] = 0.0
        self._shift[:] = 0.0
        self._shift_velocity[:] = 0.0

    def reference(
        self,
        *,
        com_plan: NDArray[np.float64],
        com_velocity_plan: NDArray[np.float64],
        zmp_plan: NDArray[np.float64],
        com: NDArray[np.float64],
        com_velocity: NDArray[np.float64],
        zmp: NDArray[np.float64],
        support: NDArray[np.float64],
    ) -> Reference:
        """The reference from the plan (already on the measured stance sole) and the estimate.

        Arguments are (2,) world-frame vectors: the plan's CoM, CoM velocity and ZMP, the
        estimated CoM and CoM velocity, the measured ZMP (NaN without contact), and
        ``support`` the corners (k, 2) of the support polygon of the soles on the ground.
        """
        gains, T = self.gains, self.T
        if self.feedback == "com":
            return Reference(com_plan, com_velocity_plan, zmp_plan, np.zeros(2))
        limit = gains.offset_limit
        if np.isfinite(zmp).all():
            rate = gains.gain_zmp * (zmp_plan - zmp)
            self._offset = np.clip(self._offset + T * rate, -limit, limit)
        offset = self._offset
        command = zmp_plan
        if self.feedback == "dcm":
            omega = self.omega
            dcm_error = (com + com_velocity / omega) - (com_plan + offset + com_velocity_plan / omega)
            command = _clip_to_polygon(zmp_plan + (1.0 + gains.gain_dcm / omega) * dcm_error, support)
            leak = gains.gain_p  # δ returns to zero at the CoM task's rate
            acceleration = omega**2 * (self._shift - (command - zmp_plan)) - 2 * leak * self._shift_velocity
            acceleration -= leak**2 * self._shift
            self._shift_velocity = self._shift_velocity + T * acceleration
            self._shift = np.clip(self._shift + T * self._shift_velocity, -limit, limit)
            offset = offset + self._shift
            return Reference(com_plan + offset, com_velocity_plan + self._shift_velocity, command, offset)
        return Reference(com_plan + offset, com_velocity_plan, command, offset.copy())


def _clip_to_polygon(point: NDArray[np.float64], corners: NDArray[np.float64]) -> NDArray[np.float64]:
    """The nearest point of the convex hull of ``corners`` (k, 2) to ``point`` (2,)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(corners)
    inside = hull.equations[:, :2] @ point + hull.equations[:, 2] <= 0
    if inside.all():
        return point
    vertices = corners[hull.vertices]
    best, best_distance = point, math.inf
    for a, b in zip(vertices, np.roll(vertices, -1, axis=0)):
        edge = b - a
        u = float(np.clip((point - a) @ edge / (edge @ edge), 0.0, 1.0))
        candidate = a + u * edge
        distance = float(np.sum((candidate - point) ** 2))
        if distance < best_distance:
            best, best_distance = candidate, distance
    return best
