"""Stability certificate of the sampled Jacobi Compensation loop, linearised at an equilibrium.

Beyond the paper's Lyapunov bound (Sec. IV-B, eq. 14), which only says "slowly enough": the
closed loop of Fig. 5 (fixed-base plant, joint PD, compensator at period T with the SR-inverse,
eq. 16) is linearised about q_a = q_d = q*, task errors zero, and its one-sample transition
matrix is built exactly. With δ for deviations from the equilibrium:

* plant + PD: M(q*) δq̈ = -K_P δq - K_D δq̇ + K_P δq_d + K_D δq̇_d - (∂g/∂q) δq, where the
  gravity stiffness ∂g/∂q (Pinocchio) is kept only when the PD does not add g(q) (eq. 11);
* compensator at sample k: q̇_c = -J^* [Γ_P J_t δq_k + Γ_D J_t δq̇_k; 0] (constraint rows have
  c = 0), δΔq_k = δΔq_{k-1} + T q̇_c, and q_d = q* + δΔq_k, q̇_d = q̇_c held over T;
* state z_k = [δq_k, δq̇_k, δΔq_{k-1}] (3n,), z_{k+1} = A z_k.

The equilibria form a subspace (the redundancy, and the constraint rows, which hold a
velocity, not a position), so A has the eigenvalue 1 on it. Those *structural* eigenvalues are
removed by deflation with their known eigenvectors rather than by a threshold on |λ - 1|, which
would also catch genuine slow modes (λ ≈ 1 - T Γ_P / (1 + Γ_D) is within 1e-4 of 1 for small T).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, get_args

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import expm

from .._validation import as_gain, as_vector, non_negative, positive
from ..compensator import DEFAULT_T
from ..errors import InvalidBracket, InvalidParameter, RobotModelError
from ..inverses import DEFAULT_K, SRInverse
from ..models.robot import Robot
from ..sim.plant import DEFAULT_TIMESTEP
from ..stack import TaskStack
from ..tasks import Constraint, Task

__all__ = [
    "DEFAULT_PLANT_MODEL",
    "STRUCTURAL_TOLERANCE",
    "PlantModel",
    "StabilityCertificate",
    "certificate",
    "largest_stable_gain",
]

PlantModel = Literal["continuous", "euler"]
"""How PD + plant are discretised over one sample T with the command held (zero-order hold).

``"continuous"``: the linear ODE solved exactly over T (``expm`` of the augmented matrix), i.e.
an analogue PD. ``"euler"``: what `jacomp.sim.simulate` runs, the PD evaluated at every physics
step ``timestep`` and MuJoCo's semi-implicit Euler (v += dt q̈, then q += dt v).
"""

DEFAULT_PLANT_MODEL: PlantModel = "euler"
"""The plant model that matches the MuJoCo simulation: at the 1 kHz defaults the PD's damping
pole K_D / M is a fair fraction of 1 / dt, which the continuous model misses."""

STRUCTURAL_TOLERANCE = 1e-10
"""Relative size below which a singular value of J^* Γ_P J_t counts as zero (an equilibrium
direction). Exact zeros come out near 1e-16; a genuine one is about Γ_P σ_min² / (σ_min² + k)."""


@dataclass(frozen=True)
class StabilityCertificate:
    """Linear stability of the sampled loop at q*: eigenvalues without the structural ones."""

    eigenvalues: NDArray[np.complex128]
    """Eigenvalues of the one-sample map on the complement of the equilibria (3n - s,),
    by decreasing modulus."""
    spectral_radius: float
    """Largest modulus among ``eigenvalues``; the loop is locally stable iff it is below 1."""
    stable: bool
    structural_count: int
    """s: equilibrium directions (eigenvalue exactly 1), n - m_t for a full-rank task Jacobian."""
    matrix: NDArray[np.float64] = field(repr=False)
    """The one-sample transition A (3n, 3n) of z = [δq, δq̇, δΔq_{k-1}]."""
    structural_basis: NDArray[np.float64] = field(repr=False)
    """Orthonormal basis (3n, s) of the equilibria, on which A is the identity."""


class _Linearisation:
    """What does not depend on Γ_P, Γ_D: J and J^* at q*, and the held-input plant map over T."""

    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[Task],
        constraints: Sequence[Constraint],
        *,
        q: ArrayLike,
        K_P: ArrayLike,
        K_D: ArrayLike,
        T: float,
        k: float,
        timestep: float,
        plant_model: PlantModel,
        gravity_compensation: bool,
    ) -> None:
        if robot.floating_base:
            raise RobotModelError(
                f"{robot.name} has a floating base; the stability certificate is for fixed-base "
                "robots (the support contact is not part of the linear model)"
            )
        if plant_model not in get_args(PlantModel):
            raise InvalidParameter(
                f"plant_model must be one of {', '.join(get_args(PlantModel))}, got {plant_model!r}"
            )
        n = robot.n_joints
        q = as_vector(q, robot.nq, "q")
        self.K_P = as_gain(K_P, n, "K_P")
        K_D = as_gain(K_D, n, "K_D")
        self.T = positive(T, "T (sample period, s)")
        k = non_negative(k, "k (SR-inverse weighting)")
        dt, substeps = self.T, 1
        if plant_model == "euler":
            dt = positive(timestep, "timestep (physics step, s)")
            substeps = round(self.T / dt)
            if substeps < 1 or abs(substeps * dt - self.T) > 1e-9:
                raise InvalidParameter(
                    f"the sample period T = {self.T} s must be a multiple of timestep {dt} s"
                )
        stack = TaskStack(robot, tasks, constraints)
        self.n, self.m_t = n, stack.m_t
        self.J = stack.jacobian(q)  # (m, n)
        self.J_star = SRInverse(k).matrix(self.J)  # (n, m), eq. (16)
        model, data = robot.model, robot.model.createData()
        joints = np.ix_(robot.idx_v, robot.idx_v)
        M = robot.mass_matrix(q, data)[joints]
        self.gravity_stiffness = np.zeros((n, n))
        if not gravity_compensation:  # with g(q) added from an exact model, -∂g/∂q cancels
            self.gravity_stiffness = pin.computeGeneralizedGravityDerivatives(model, data, q)[joints]
        # ÿ = A21 δq + A22 δq̇ + B2 [δq_d; δq̇_d]
        M_inv = np.linalg.inv(M)
        A21 = -M_inv @ (np.diag(self.K_P) + self.gravity_stiffness)
        A22 = -M_inv * K_D
        B2 = np.hstack([M_inv * self.K_P, M_inv * K_D])  # (n, 2n)
        zero, eye = np.zeros((n, n)), np.eye(n)
        if plant_model == "continuous":
            generator = np.block(
                [
                    [zero, eye, np.zeros((n, 2 * n))],
                    [A21, A22, B2],
                    [np.zeros((2 * n, 4 * n))],
                ]
            )
            held = expm(self.T * generator)  # exact zero-order hold
        else:  # one physics step: v+ = v + dt ÿ(q, v), q+ = q + dt v+; the input stays
            step_v = np.hstack([dt * A21, eye + dt * A22, dt * B2])  # (n, 4n)
            step_q = np.hstack([eye, zero, np.zeros((n, 2 * n))]) + dt * step_v
            step = np.vstack([step_q, step_v, np.hstack([np.zeros((2 * n, 2 * n)), np.eye(2 * n)])])
            held = np.linalg.matrix_power(step, substeps)
        self.Phi = held[: 2 * n, : 2 * n]  # (2n, 2n) state over T
        self.Gamma = held[: 2 * n, 2 * n :]  # (2n, 2n) held input [δq_d; δq̇_d] over T

    def certificate(self, gain_p: NDArray[np.float64], gain_d: NDArray[np.float64]) -> StabilityCertificate:
        n, m_t, T = self.n, self.m_t, self.T
        J_t, J_star_t = self.J[:m_t], self.J_star[:, :m_t]
        G_P = J_star_t @ (gain_p[:, None] * J_t)  # q̇_c = -G_P δq - G_D δq̇   (n, n)
        G_D = J_star_t @ (gain_d[:, None] * J_t)
        eye, zero = np.eye(n), np.zeros((n, n))
        v_c = np.hstack([-G_P, -G_D, zero])  # (n, 3n)
        dq = np.hstack([-T * G_P, -T * G_D, eye])  # δΔq_k  (n, 3n)
        plant = np.hstack([self.Phi, np.zeros((2 * n, n))]) + self.Gamma @ np.vstack([dq, v_c])
        A = np.vstack([plant, dq])  # (3n, 3n)
        basis = self._equilibria(G_P)
        s = basis.shape[1]
        Q, _ = np.linalg.qr(basis, mode="complete")
        complement = Q[:, s:]
        # A leaves span(basis) invariant, so in the basis Q it is block upper triangular and the
        # remaining eigenvalues are those of the lower-right block.
        eigenvalues = np.linalg.eigvals(complement.T @ A @ complement)
        eigenvalues = eigenvalues[np.argsort(-np.abs(eigenvalues), kind="stable")]
        radius = float(np.abs(eigenvalues).max()) if eigenvalues.size else 0.0
        return StabilityCertificate(eigenvalues.astype(np.complex128), radius, radius < 1.0, s, A, Q[:, :s])

    def _equilibria(self, G_P: NDArray[np.float64]) -> NDArray[np.float64]:
        """Orthonormal basis (3n, s) of {z : A z = z}: δq ∈ ker G_P, δq̇ = 0, and δΔq such that
        the PD holds δq against gravity, K_P (δΔq - δq) = (∂g/∂q) δq."""
        _, sigma, vt = np.linalg.svd(G_P)
        null = vt[sigma <= STRUCTURAL_TOLERANCE * max(sigma[0], np.finfo(float).tiny)].T  # (n, s)
        offset = null + (self.gravity_stiffness @ null) / self.K_P[:, None]
        basis = np.vstack([null, np.zeros_like(null), offset])
        if basis.shape[1] == 0:
            return basis
        Q, _ = np.linalg.qr(basis)
        return Q


def _gains(
    linearisation: _Linearisation, gain_p: ArrayLike, gain_d: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    m_t = linearisation.m_t
    return (
        as_gain(gain_p, m_t, "gain_p (Γ_P per task row, 1/s)"),
        as_gain(gain_d, m_t, "gain_d (Γ_D per task row)", allow_zero=True),
    )


def certificate(
    robot: Robot,
    tasks: Sequence[Task],
    constraints: Sequence[Constraint] = (),
    *,
    q: ArrayLike,
    K_P: ArrayLike,
    K_D: ArrayLike,
    gain_p: ArrayLike,
    gain_d: ArrayLike,
    T: float = DEFAULT_T,
    k: float = DEFAULT_K,
    timestep: float = DEFAULT_TIMESTEP,
    plant_model: PlantModel = DEFAULT_PLANT_MODEL,
    gravity_compensation: bool = False,
) -> StabilityCertificate:
    """Local stability of PD + compensator about the equilibrium at q* = ``q`` (nq,).

    K_P (N m/rad), K_D (N m s/rad): scalars or per joint (n,). Γ_P (1/s) > 0 and Γ_D >= 0:
    scalars or per task row (m_t,); the tasks' own gains are ignored. T: sample period (s),
    k: SR-inverse weighting (eq. 16), ``timestep``: the PD and physics step (s) of the
    ``"euler"`` plant model. ``gravity_compensation``: the PD adds g(q) from an exact model, so
    the gravity stiffness cancels. Raises `RobotModelError` for a floating base, `InvalidGain`
    for a non-positive gain, `InvalidParameter` for T, k or timestep, `ShapeMismatch` for q.
    """
    linearisation = _Linearisation(
        robot,
        tasks,
        constraints,
        q=q,
        K_P=K_P,
        K_D=K_D,
        T=T,
        k=k,
        timestep=timestep,
        plant_model=plant_model,
        gravity_compensation=gravity_compensation,
    )
    return linearisation.certificate(*_gains(linearisation, gain_p, gain_d))


def largest_stable_gain(
    robot: Robot,
    tasks: Sequence[Task],
    constraints: Sequence[Constraint] = (),
    *,
    q: ArrayLike,
    K_P: ArrayLike,
    K_D: ArrayLike,
    gain_d: ArrayLike,
    T: float = DEFAULT_T,
    k: float = DEFAULT_K,
    timestep: float = DEFAULT_TIMESTEP,
    plant_model: PlantModel = DEFAULT_PLANT_MODEL,
    gravity_compensation: bool = False,
    low: float = 0.1,
    high: float = 1000.0,
    tolerance: float = 1e-3,
) -> float:
    """The Γ_P (1/s, equal on all task rows) at which the linearised loop first loses stability.

    The interval [low, high] is scanned on a geometric grid for the first unstable Γ_P, which is
    then bracketed by bisection to ``tolerance`` (1/s); the midpoint of the final bracket is
    returned. Raises `InvalidBracket` when the loop is unstable at ``low`` or stable up to ``high``.
    Other arguments as in `certificate`.
    """
    low = positive(low, "low (Γ_P, 1/s)")
    high = positive(high, "high (Γ_P, 1/s)")
    tolerance = positive(tolerance, "tolerance (Γ_P, 1/s)")
    if not low < high:
        raise InvalidParameter(f"expected low < high, got low = {low}, high = {high}")
    linearisation = _Linearisation(
        robot,
        tasks,
        constraints,
        q=q,
        K_P=K_P,
        K_D=K_D,
        T=T,
        k=k,
        timestep=timestep,
        plant_model=plant_model,
        gravity_compensation=gravity_compensation,
    )
    _, gain_d = _gains(linearisation, 1.0, gain_d)
    ones = np.ones(linearisation.m_t)

    def stable(gain_p: float) -> bool:
        return linearisation.certificate(gain_p * ones, gain_d).stable

    if not stable(low):
        raise InvalidBracket(
            f"the loop is already unstable at Γ_P = {low:g} 1/s, the lower end of the search: no "
            f"stable task gain with these K_P, K_D, Γ_D, T and k (or search lower: the argument low)"
        )
    # A coarse scan first, so that a stable island beyond the first instability is not taken.
    grid = np.geomspace(low, high, max(2, math.ceil(8 * math.log2(high / low)) + 1))
    unstable = next((i for i, g in enumerate(grid) if not stable(float(g))), None)
    if unstable is None:
        raise InvalidBracket(
            f"the loop is stable up to Γ_P = {high:g} 1/s, the upper end of the search (search higher: "
            f"the argument high)"
        )
    a, b = float(grid[unstable - 1]), float(grid[unstable])
    while b - a > tolerance:
        middle = 0.5 * (a + b)
        a, b = (middle, b) if stable(middle) else (a, middle)
    return 0.5 * (a + b)
