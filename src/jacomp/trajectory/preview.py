"""ZMP preview control on the cart-table model (Kajita et al., ICRA 2003).

S. Kajita, F. Kanehiro, K. Kaneko, K. Fujiwara, K. Harada, K. Yokoi, H. Hirukawa, "Biped walking
pattern generation by using preview control of zero-moment point", ICRA 2003. The gains are those of
the optimal preview servo with integral action of T. Katayama, T. Ohki, T. Inoue, T. Kato, "Design
of an optimal controller for a discrete-time system subject to previewable demand", Int. J.
Control 41(3), 1985, which Kajita's paper uses.

Per horizontal axis the state is x = [c, ċ, c̈] (CoM position, velocity, acceleration), the input
is the CoM jerk u, sampled every T, and the output is the cart-table ZMP p = C x with
C = [1, 0, -z_c/g]. Equations are named by what they are rather than by number.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .._validation import as_vector, non_negative, positive
from ..compensator import DEFAULT_T
from ..errors import InvalidParameter, NonFiniteValue, ShapeMismatch

__all__ = ["PreviewController", "PreviewResult", "cart_table_zmp"]


class PreviewResult(NamedTuple):
    """CoM trajectory produced by preview control, one row per sample, one column per axis (x, y)."""

    com: NDArray[np.float64]
    """CoM position c(k) in m, (N, 2) (or (N, 1) for a one-axis reference)."""
    com_velocity: NDArray[np.float64]
    """ċ(k) in m/s."""
    com_acceleration: NDArray[np.float64]
    """c̈(k) in m/s²."""
    zmp: NDArray[np.float64]
    """ZMP of the cart-table model actually produced, p(k) = C x(k), in m."""


def cart_table_zmp(
    com: ArrayLike, com_acceleration: ArrayLike, *, com_height: float, gravity: float = 9.81
) -> NDArray[np.float64]:
    """ZMP of the cart-table model, p = c - (z_c / g) c̈ in m (Kajita 2003).

    ``com`` (m) and ``com_acceleration`` (m/s²) are arrays of the same shape; ``com_height`` is
    z_c in m, ``gravity`` g in m/s².
    """
    z_c = positive(com_height, "com_height")
    g = positive(gravity, "gravity")
    c = _finite_array(com, "com")
    ddc = _finite_array(com_acceleration, "com_acceleration")
    if c.shape != ddc.shape:
        raise ShapeMismatch(f"com_acceleration: expected shape {c.shape} (that of com), got {ddc.shape}")
    return c - (z_c / g) * ddc


@dataclass(frozen=True)
class PreviewController:
    """Kajita's ZMP preview controller with integral action (Katayama's servo), per horizontal axis.

    The control law is Kajita's preview servo

        u(k) = -Gi Σ_{i=0..k} e(i) - Gx x(k) - Σ_{j=1..N_L} Gd(j) p_ref(k+j),  e = C x - p_ref,

    with the gains that minimise Σ Qe e² + Δxᵀ Qx Δx + R Δu² on Katayama's augmented system
    [e(k); Δx(k)] (Δ: difference between successive samples).
    ``com_height`` z_c in m, ``T`` sample period in s (jacomp's 4 ms by default), ``preview_time``
    in s (N_L = round(preview_time / T) samples), ``gravity`` in m/s². ``Qx`` weights the
    incremental state as Qx·I₃. Defaults are the paper's (1.6 s, Qe = 1, Qx = 0, R = 1e-6).
    """

    com_height: float
    T: float = DEFAULT_T
    preview_time: float = 1.6
    Qe: float = 1.0
    Qx: float = 0.0
    R: float = 1e-6
    gravity: float = 9.81

    A: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    """Cart-table state matrix (3, 3): x(k+1) = A x(k) + B u(k)."""
    B: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    """Input (jerk) matrix (3,)."""
    C: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    """Output matrix (3,): p = C x."""
    Gi: float = field(init=False, repr=False, compare=False)
    """Integral gain on Σ e, in 1/s³ (m/s³ of jerk per m of summed ZMP error)."""
    Gx: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    """State feedback gain (3,)."""
    Gd: NDArray[np.float64] = field(init=False, repr=False, compare=False)
    """Preview gains (N_L,): Gd[j - 1] multiplies p_ref(k + j); Gd[0] = -Gi."""

    def __post_init__(self) -> None:
        z_c = positive(self.com_height, "com_height")
        T = positive(self.T, "T")
        preview_time = positive(self.preview_time, "preview_time")
        Qe = positive(self.Qe, "Qe")
        Qx = non_negative(self.Qx, "Qx")
        R = positive(self.R, "R")
        g = positive(self.gravity, "gravity")
        steps = round(preview_time / T)
        if steps < 1:
            raise InvalidParameter(
                f"preview_time must be at least one sample period T = {T} s, got {preview_time} s"
            )
        for name, value in (
            ("com_height", z_c),
            ("T", T),
            ("preview_time", preview_time),
            ("Qe", Qe),
            ("Qx", Qx),
            ("R", R),
            ("gravity", g),
        ):
            object.__setattr__(self, name, value)

        A = np.array([[1.0, T, T**2 / 2.0], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
        B = np.array([T**3 / 6.0, T**2 / 2.0, T])
        C = np.array([1.0, 0.0, -z_c / g])
        Gi, Gx, Gd = _preview_gains(A, B, C, Qe=Qe, Qx=Qx, R=R, steps=steps)
        for name, array in (("A", A), ("B", B), ("C", C), ("Gi", Gi), ("Gx", Gx), ("Gd", Gd)):
            if isinstance(array, np.ndarray):
                array.flags.writeable = False
            object.__setattr__(self, name, array)

    @property
    def preview_steps(self) -> int:
        """Preview horizon N_L in samples."""
        return int(self.Gd.shape[0])

    def track(self, zmp_ref: ArrayLike, *, com0: ArrayLike | None = None) -> PreviewResult:
        """CoM trajectory whose cart-table ZMP follows ``zmp_ref`` (m), sampled every ``T``.

        ``zmp_ref`` is (N, 2) for the x and y axes, or (N,) for one axis (results are then
        (N, 1)); past its end the last value is held for the preview. ``com0`` is the initial CoM
        position in m (default ``zmp_ref[0]``); the CoM starts at rest. Row k of the result is the
        state x(k) before the input u(k) is applied.

        Because the CoM starts at rest, a reference that already changes within the first
        ``preview_time`` cannot be tracked well (the controller would have had to start earlier):
        begin with a standing phase at least ``preview_time`` long.
        """
        ref = _finite_array(zmp_ref, "zmp_ref")
        if ref.ndim == 1:
            ref = ref[:, None]
        elif ref.ndim != 2 or ref.shape[1] != 2:
            raise ShapeMismatch(f"zmp_ref: expected (N, 2) or (N,), got shape {ref.shape}")
        n, axes = ref.shape
        if n == 0:
            raise ShapeMismatch("zmp_ref: expected (N, 2) or (N,) with N >= 1, got no samples")
        if com0 is None:
            c0 = ref[0].copy()
        else:
            c0 = as_vector(np.reshape(com0, 1) if axes == 1 and np.ndim(com0) == 0 else com0, axes, "com0")

        # Positions relative to com0: with a truncated horizon Gx[0] + Σ Gd ≠ 0 (+0.4 % of Gx[0]
        # for the defaults), so the law in absolute coordinates would push a CoM at rest over a
        # constant reference away from it. Relative to com0 it is Katayama's incremental law
        # summed from rest, and the result does not depend on where the origin is.
        ref = ref - c0
        # Preview term f(k) = Σ_j Gd(j) p_ref(k+j), with the last reference value held.
        steps = self.preview_steps
        padded = np.concatenate([ref, np.repeat(ref[-1:], steps, axis=0)])  # (N + N_L, axes)
        preview = np.column_stack(
            [np.correlate(padded[1:, a], self.Gd, mode="valid") for a in range(axes)]
        )  # (N, axes)

        # The closed loop on z = [x(k); Σ_{i<k} e(i)] is z(k+1) = M z(k) + drive(k), linear in
        # p_ref(k) and f(k); only this 4 x 4 recursion is left to the Python loop.
        A, B, C, Gi, Gx = self.A, self.B, self.C, self.Gi, self.Gx
        M = np.zeros((4, 4))
        M[:3, :3] = A - np.outer(B, Gx + Gi * C)
        M[:3, 3] = -Gi * B
        M[3, :3] = C
        M[3, 3] = 1.0
        drive = np.empty((n, 4, axes))
        drive[:, :3, :] = B[None, :, None] * (Gi * ref - preview)[:, None, :]
        drive[:, 3, :] = -ref

        states = np.empty((n, 4, axes))
        z = np.zeros((4, axes))
        for k in range(n):
            states[k] = z
            z = M @ z + drive[k]
        x = states[:, :3, :]
        return PreviewResult(
            com=x[:, 0, :] + c0,
            com_velocity=x[:, 1, :].copy(),
            com_acceleration=x[:, 2, :].copy(),
            zmp=np.einsum("i,kia->ka", C, x) + c0,
        )


def _preview_gains(
    A: NDArray[np.float64],
    B: NDArray[np.float64],
    C: NDArray[np.float64],
    *,
    Qe: float,
    Qx: float,
    R: float,
    steps: int,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Gi, Gx (3,) and Gd (steps,) from the DARE of the augmented system (Katayama 1985)."""
    # Katayama's augmented state [e(k); Δx(k)]: e(k+1) = e(k) + C A Δx(k) + C B Δu(k) - Δp_ref(k+1).
    At = np.zeros((4, 4))
    At[0, 0] = 1.0
    At[0, 1:] = C @ A
    At[1:, 1:] = A
    Bt = np.concatenate([[C @ B], B])[:, None]  # (4, 1)
    Qt = np.diag([Qe, Qx, Qx, Qx])
    try:
        P = scipy.linalg.solve_discrete_are(At, Bt, Qt, np.array([[R]]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise InvalidParameter(f"no stabilising Riccati solution for Qe={Qe}, Qx={Qx}, R={R}: {exc}") from exc
    scale = 1.0 / (R + float((Bt.T @ P @ Bt)[0, 0]))
    K = scale * (Bt.T @ P @ At)[0]  # (4,) = [Gi, Gx]
    Ac = At - Bt @ K[None, :]
    # Gd(j) = -(R + B̃ᵀPB̃)⁻¹ B̃ᵀ (Ãcᵀ)^(j-1) P Ĩ, so Gd(1) = -Gi.
    Gd = np.empty(steps)
    X = -P[:, 0]
    for j in range(steps):
        Gd[j] = scale * float(Bt[:, 0] @ X)
        X = Ac.T @ X
    if not (np.isfinite(K).all() and np.isfinite(Gd).all()):
        raise NonFiniteValue(f"preview gains are not finite for Qe={Qe}, Qx={Qx}, R={R}")
    return float(K[0]), K[1:].copy(), Gd


def _finite_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """``value`` as a new finite float array (any shape)."""
    try:
        array = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeMismatch(f"{name}: expected an array of numbers, got {value!r}") from exc
    if not np.isfinite(array).all():
        bad = np.argwhere(~np.isfinite(array))[0].tolist()
        raise NonFiniteValue(f"{name}: NaN or Inf at index {bad}")
    return array
