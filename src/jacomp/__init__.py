"""jacomp: online Jacobi Compensation of precalculated humanoid trajectories.

After D. Wollherr and M. Buss, "Posture Modification for Biped Humanoid Robots Based on
Jacobian Method". Equation numbers in docstrings refer to that paper.
"""

import os
import sys

if sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    # a headless Linux machine: MuJoCo picks its OpenGL backend when it is first imported, and only
    # OSMesa renders there without a GPU (jacomp.sim.render); set MUJOCO_GL to choose another
    os.environ["MUJOCO_GL"] = "osmesa"

from .compensator import DEFAULT_T, Compensator, Correction
from .errors import (
    CampaignMismatch,
    ConfigError,
    DatabaseFormatError,
    FrameNotFound,
    GaitNotFound,
    InvalidAxes,
    InvalidBracket,
    InvalidGain,
    InvalidParameter,
    InvalidTaskSet,
    JacompError,
    JointLimitExceeded,
    NonFiniteValue,
    ResultsFormatError,
    RobotModelError,
    ShapeMismatch,
    SingularJacobian,
    TrajectoryFormatError,
    UnreachablePlan,
)
from .inverses import DEFAULT_K, PseudoInverse, SRInverse, pseudoinverse, sr_inverse
from .limits import JointLimits
from .models import Robot, builtin_robots, load_robot, load_urdf
from .stack import TaskStack
from .state import Kinematics, RobotState
from .tasks import ComTask, Constraint, FrameTask, Task

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_K",
    "DEFAULT_T",
    "CampaignMismatch",
    "ComTask",
    "Compensator",
    "ConfigError",
    "Constraint",
    "Correction",
    "DatabaseFormatError",
    "FrameNotFound",
    "FrameTask",
    "GaitNotFound",
    "InvalidAxes",
    "InvalidBracket",
    "InvalidGain",
    "InvalidParameter",
    "InvalidTaskSet",
    "JacompError",
    "JointLimitExceeded",
    "JointLimits",
    "Kinematics",
    "NonFiniteValue",
    "PseudoInverse",
    "ResultsFormatError",
    "Robot",
    "RobotModelError",
    "RobotState",
    "SRInverse",
    "ShapeMismatch",
    "SingularJacobian",
    "Task",
    "TaskStack",
    "TrajectoryFormatError",
    "UnreachablePlan",
    "builtin_robots",
    "load_robot",
    "load_urdf",
    "pseudoinverse",
    "sr_inverse",
]
