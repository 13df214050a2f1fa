"""Simulation: the MuJoCo plant, joint PD control and the closed loop (Sec. III, Fig. 5)."""

from .disturbances import ModelErrors, Payload, Push, Slope
from .loop import SimulationLog, simulate
from .pd import DEFAULT_K_D, DEFAULT_K_P, JointPD
from .plant import DEFAULT_TIMESTEP, MujocoPlant

__all__ = [
    "DEFAULT_K_D",
    "DEFAULT_K_P",
    "DEFAULT_TIMESTEP",
    "JointPD",
    "ModelErrors",
    "MujocoPlant",
    "Payload",
    "Push",
    "SimulationLog",
    "Slope",
    "simulate",
]
