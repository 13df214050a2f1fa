"""The Lyapunov velocity bound of Sec. IV-B, eq. (14), and a limiter that enforces it.

With diagonal K_P, K_D, the derivative of V = ½ q̇ᵀ M q̇ + ½ q_eᵀ K_P q_e (eq. 8; the paper
writes q for the PD error q_e = q_d - q_a in the potential term) splits into joints, V̇ = Σ V̇_i,
and V̇_i < 0 bounds the compensation velocity q̇_c,i. Three readings are offered (`BoundForm`):

``"paper"``
    eq. (14) exactly as printed: b_i = k_d q̇_a² / (k_p q_e²) - q̇_ref + 2 q̇_a, with
    q̇_c < b_i where q̇_e > 0 and q̇_c > b_i where q̇_e < 0.
``"derived"``
    the bound that eq. (13) actually gives. (13) is printed with +k_d q̇_a², (12) with -k_d q̇_a²;
    taking (12): V̇_i = (q̇_ref - 2 q̇_a + q̇_c) k_p q_e - k_d q̇_a², so b_i = k_d q̇_a² / (k_p q_e)
    - q̇_ref + 2 q̇_a with q̇_c < b_i where q_e > 0 and q̇_c > b_i where q_e < 0. Note that (12)
    follows from (11), whose τ = -K_P q_e is positive feedback on q_e = q_d - q_a: a sign slip.
``"pd"``
    the same derivation for the controller jacomp runs, τ = K_P q_e + K_D (q̇_d - q̇_a) + g
    (Sec. III with the gravity term of eq. 11): V̇_i = (q̇_ref + q̇_c)(k_p q_e + k_d q̇_a)
    - k_d q̇_a², so with s_i = k_p q_e + k_d q̇_a, b_i = k_d q̇_a² / s_i - q̇_ref and q̇_c < b_i
    where s_i > 0, q̇_c > b_i where s_i < 0. This V̇ matches the measured dV/dt of a simulation
    (tests: within 5 %, where eq. (12) as printed is off by a factor of 3).

What the limiter enforces. Enforcing the ``"pd"`` bound strictly stalls a correction that starts
from rest: with q̇_a = 0 no energy is being dissipated, so any q̇_c raises V, and the limiter
holds q̇_c at 0 until the PD has moved the joints. The default limiter therefore uses the
``"derived"`` bound, the paper's own condition with its algebra corrected: it is not V̇ <= 0 for
jacomp's PD, but it slows the posture change whenever the joints move against the correction,
which is what damps the oscillation of a too high Γ_P (tests: Γ_P = 20 on scara4, unstable
without the limiter, settles to 1 mm within 3 s with it).

Assumptions, and where the result is not conclusive:
- d/dt (½ q̇ᵀ M q̇) = q̇ᵀ (τ - g) needs the skew symmetry of Ṁ - 2C, a fixed base, no friction,
  no contacts and the gravity term cancelled exactly; on a walking robot contact forces do work
  and the argument does not apply as such.
- K_P, K_D must be diagonal for the split into joints; V̇_i < 0 for every joint is sufficient for
  V̇ < 0, not necessary.
- V is a Lyapunov function of the regulation error only for a constant reference; with q̇_ref ≠ 0
  the terms in q̇_ref are the power the motion needs (Sec. IV-B).
- Lyapunov's theorem cannot prove instability (the paper's footnote): a violated bound says
  nothing about the loop, only that this V does not decrease.
- Where the divisor is 0 (q_e = 0, or s = 0) V̇_i = -k_d q̇_a² <= 0 whatever q̇_c: no bound.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import as_gain
from .errors import InvalidParameter

__all__ = ["BoundForm", "LyapunovLimiter", "VelocityBound", "velocity_bound"]

BoundForm = Literal["paper", "derived", "pd"]
"""Reading of the Lyapunov bound (14): as printed, as derived, or for the PD law of eq. (11)."""
_FORMS = ("paper", "derived", "pd")


class VelocityBound(NamedTuple):
    """Per-joint bound of eq. (14): q̇_c,i < bound_i where sign_i > 0, > bound_i where sign_i < 0."""

    bound: NDArray[np.float64]
    sign: NDArray[np.float64]
    """+1, -1, or 0 where no bound applies."""

    def violated(self, v_c: ArrayLike) -> NDArray[np.bool_]:
        """Joints (or samples x joints) where q̇_c breaks the bound."""
        v_c = np.asarray(v_c, dtype=float)
        return ((self.sign > 0) & (v_c >= self.bound)) | ((self.sign < 0) & (v_c <= self.bound))


def velocity_bound(
    *,
    q_e: ArrayLike,
    v_a: ArrayLike,
    v_t: ArrayLike,
    v_c: ArrayLike | None = None,
    K_P: ArrayLike,
    K_D: ArrayLike,
    form: BoundForm = "pd",
) -> VelocityBound:
    """The bound of eq. (14) in one of its readings (module docstring); arrays broadcast.

    q_e = q_d - q_a (rad); ``v_a`` = q̇_a, ``v_t`` = q̇_ref (the reference q̇_t) and ``v_c`` = q̇_c
    in rad/s; K_P, K_D the diagonal PD gains. The ``"paper"`` form needs q̇_c to know the sign of
    q̇_e = q̇_ref + q̇_c - q̇_a.
    """
    if form not in _FORMS:
        raise InvalidParameter(f"form must be one of {', '.join(_FORMS)}, got {form!r}")
    q_e, v_a, v_t = (np.asarray(v, dtype=float) for v in (q_e, v_a, v_t))
    k_p, k_d = np.asarray(K_P, dtype=float), np.asarray(K_D, dtype=float)
    damping = k_d * v_a**2
    with np.errstate(divide="ignore", invalid="ignore"):
        if form == "paper":
            if v_c is None:
                raise InvalidParameter("the 'paper' form needs v_c for the sign of q̇_e")
            sign = np.sign(v_t + np.asarray(v_c, dtype=float) - v_a)
            bound = damping / (k_p * q_e**2) - v_t + 2 * v_a
            sign = np.where(q_e == 0.0, 0.0, sign)
        elif form == "derived":
            sign = np.sign(q_e)
            bound = damping / (k_p * q_e) - v_t + 2 * v_a
        else:
            s = k_p * q_e + k_d * v_a
            sign = np.sign(s)
            bound = damping / s - v_t
    return VelocityBound(np.where(sign == 0.0, np.nan, bound), sign)


@dataclass(frozen=True)
class LyapunovLimiter:
    """Scales q̇_c by the largest α in [0, 1] for which the bound of eq. (14) holds on every joint.

    "The posture is altered sufficiently slowly" (Sec. IV-B), made an online rule. K_P, K_D are
    the joint PD gains (scalars or per joint, as in `jacomp.sim.JointPD`). A joint whose bound
    no α > 0 satisfies sets α = 0 (the sample adds no correction); the limiter never reverses
    q̇_c.
    """

    K_P: ArrayLike
    K_D: ArrayLike
    form: BoundForm = "derived"

    def __post_init__(self) -> None:
        if self.form not in ("derived", "pd"):
            raise InvalidParameter(f"the limiter uses the 'derived' or 'pd' form, got {self.form!r}")
        for name in ("K_P", "K_D"):  # scalars or per joint; the joint count is checked by `check`
            gain = np.asarray(getattr(self, name), dtype=float)
            checked = as_gain(gain, gain.size, name) if gain.ndim else float(as_gain(gain, 1, name)[0])
            object.__setattr__(self, name, checked)

    def check(self, n: int) -> None:
        """Raise unless the gains fit n joints (the compensator calls it at construction)."""
        for name in ("K_P", "K_D"):
            as_gain(getattr(self, name), n, f"limiter {name}")

    def scale(
        self,
        v_c: NDArray[np.float64],
        *,
        q_e: NDArray[np.float64],
        v_a: NDArray[np.float64],
        v_t: NDArray[np.float64],
    ) -> float:
        """α in [0, 1] such that α q̇_c satisfies the bound (all arrays (n,))."""
        limit = velocity_bound(q_e=q_e, v_a=v_a, v_t=v_t, K_P=self.K_P, K_D=self.K_D, form=self.form)
        # α q̇_c < b where sign > 0, i.e. α < b / q̇_c when q̇_c > 0 (and the reverse for sign < 0)
        capped = limit.sign * v_c > 0  # the bound caps α on these joints
        if not capped.any():
            return 1.0
        room = limit.sign[capped] * limit.bound[capped]  # <= 0: no α > 0 satisfies the bound
        ratio = np.where(room > 0, limit.bound[capped] / v_c[capped], 0.0)
        return float(np.clip(ratio.min(), 0.0, 1.0))
