"""Damping policies beyond a fixed k: the SR weighting chosen from the Jacobian at each sample.

All are `jacomp.inverses.Inverse` objects for the compensator (``inverse=``):

- `ManipulabilityDamping` — Y. Nakamura and H. Hanafusa, "Inverse kinematic solutions with
  singularity robustness for robot manipulator control", J. Dyn. Syst. Meas. Control 108 (1986):
  k = k_0 (1 - w / w_0)² when the manipulability w = sqrt(det(J Jᵀ)) (Yoshikawa) is below w_0,
  else 0.
- `SigmaMinDamping` — S. Chiaverini, "Singularity-robust task-priority redundancy resolution for
  real-time kinematic control of robot manipulators", IEEE T-RA 13(3) (1997), after A. A.
  Maciejewski and C. A. Klein (1988): k = (1 - (σ_m / ε)²) k_max when the smallest singular value
  σ_m is below ε, else 0.
- `SelectivelyDampedLS` — S. R. Buss and J.-S. Kim, "Selectively damped least squares for inverse
  kinematics", J. Graphics Tools 10(3) (2005): each singular direction's joint increment is
  clamped by its own bound γ_i = min(1, N_i / M_i) γ_max, then the sum by γ_max.

k has the units of σ² (m²/rad² for position rows); w those of σ^m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ._validation import positive
from .errors import SingularJacobian
from .inverses import InverseSolution, SRInverse

__all__ = ["ManipulabilityDamping", "SelectivelyDampedLS", "SigmaMinDamping", "manipulability"]


def manipulability(jacobian: NDArray[np.float64]) -> float:
    """Yoshikawa's manipulability w = sqrt(det(J Jᵀ)) = Π σ_i."""
    return float(np.prod(np.linalg.svd(jacobian, compute_uv=False)))


class _AdaptiveDamping:
    """An SR-inverse (eq. 16) whose weight k = `damping` (J) is chosen at each sample."""

    def damping_from_sigma(self, sigma: NDArray[np.float64]) -> NDArray[np.float64]:
        """k for singular values sigma (..., m), decreasing along the last axis (vectorised)."""
        raise NotImplementedError

    def damping(self, jacobian: NDArray[np.float64]) -> float:
        sigma = np.linalg.svd(jacobian, compute_uv=False).astype(np.float64, copy=False)
        return float(self.damping_from_sigma(sigma))

    def solve(self, jacobian: NDArray[np.float64], rhs: NDArray[np.float64]) -> InverseSolution:
        """q̇ (n,) for J (m, n) and the task velocity rhs (m,), as Buss & Kim's SDLS increment over T."""
        return SRInverse(self.damping(jacobian)).solve(jacobian, rhs)


@dataclass(frozen=True)
class ManipulabilityDamping(_AdaptiveDamping):
    """k = k_0 (1 - w/w_0)² for w < w_0, else 0 (Nakamura & Hanafusa 1986)."""

    w0: float
    k0: float

    def __post_init__(self) -> None:
        positive(self.w0, "w0 (manipulability threshold)")
        positive(self.k0, "k0 (largest damping)")

    def damping_from_sigma(self, sigma: NDArray[np.float64]) -> NDArray[np.float64]:
        """k from the manipulability w = Π σ_i of the singular values sigma (..., m)."""
        w = np.prod(sigma, axis=-1)
        return np.where(w < self.w0, self.k0 * (1.0 - w / self.w0) ** 2, 0.0)


@dataclass(frozen=True)
class SigmaMinDamping(_AdaptiveDamping):
    """k = (1 - (σ_m/ε)²) k_max for σ_m < ε, else 0 (Chiaverini 1997)."""

    epsilon: float
    k_max: float

    def __post_init__(self) -> None:
        positive(self.epsilon, "epsilon (singular-region width)")
        positive(self.k_max, "k_max (largest damping)")

    def damping_from_sigma(self, sigma: NDArray[np.float64]) -> NDArray[np.float64]:
        """k from the smallest singular value σ_m, the last of sigma (..., m)."""
        sigma_min = sigma[..., -1]
        return np.where(sigma_min < self.epsilon, (1.0 - (sigma_min / self.epsilon) ** 2) * self.k_max, 0.0)


def _clamp_max_abs(vector: NDArray[np.float64], bound: float) -> NDArray[np.float64]:
    largest = np.abs(vector).max()
    return vector if largest <= bound else vector * (bound / largest)


@dataclass(frozen=True)
class SelectivelyDampedLS:
    """Buss & Kim's SDLS at the compensator's sample period T.

    The task velocity is turned into the increment e = rhs T of one sample; with J = U Σ Vᵀ,
    α_i = u_iᵀ e, N_i = Σ_l |u_li| and M_i = σ_i⁻¹ Σ_j |v_ji| ρ_j with ρ_j = Σ_l |J_lj| (each task row
    counts as one end-effector coordinate), φ_i = clamp(σ_i⁻¹ α_i v_i, min(1, N_i/M_i) γ_max) and
    Δq = clamp(Σ φ_i, γ_max), where clamp scales a vector down to a largest entry of at most its
    bound. q̇ = Δq / T. γ_max (rad per sample) defaults to Buss & Kim's π/4. Directions with
    σ_i <= eps σ_1 (rank loss) are left out, as Buss & Kim do.
    """

    T: float
    """The compensator's sample period, s (the increment of one sample is rhs T)."""
    gamma_max: float = math.pi / 4

    def __post_init__(self) -> None:
        positive(self.gamma_max, "gamma_max (rad per sample)")
        positive(self.T, "T (sample period, s)")

    def solve(self, jacobian: NDArray[np.float64], rhs: NDArray[np.float64]) -> InverseSolution:
        """q̇ (n,) for J (m, n) and the task velocity rhs (m,), as Buss & Kim's SDLS increment over T."""
        U, sigma, Vt = np.linalg.svd(jacobian, full_matrices=False)
        if not sigma[0] > 0.0:
            raise SingularJacobian(math.inf, math.inf)
        rank = int(np.sum(sigma > np.finfo(float).eps * max(jacobian.shape) * sigma[0]))
        U, sigma, Vt = U[:, :rank], sigma[:rank], Vt[:rank]
        alpha = U.T @ (rhs * self.T)  # (m,)
        n_i = np.abs(U).sum(axis=0)  # (m,)
        rho = np.abs(jacobian).sum(axis=0)  # (n,)
        m_i = (np.abs(Vt) @ rho) / sigma  # (m,)
        gamma = np.minimum(1.0, n_i / m_i) * self.gamma_max
        step = np.zeros(jacobian.shape[1])
        for i in range(len(sigma)):
            step += _clamp_max_abs((alpha[i] / sigma[i]) * Vt[i], gamma[i])
        step = _clamp_max_abs(step, self.gamma_max)
        condition = (sigma[0] / sigma[-1]) ** 2 if rank == jacobian.shape[0] else math.inf
        return InverseSolution(step / self.T, condition, math.nan)
