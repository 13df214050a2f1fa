"""The jacomp exception tree: every error jacomp raises on bad input is a `JacompError`."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Literal

__all__ = [
    "CampaignMismatch",
    "ConfigError",
    "DatabaseFormatError",
    "FrameNotFound",
    "GaitNotFound",
    "InvalidAxes",
    "InvalidBracket",
    "InvalidGain",
    "InvalidParameter",
    "InvalidTaskSet",
    "JacompError",
    "JointLimitExceeded",
    "NonFiniteValue",
    "ResultsFormatError",
    "RobotModelError",
    "ShapeMismatch",
    "SingularJacobian",
    "TrajectoryFormatError",
    "UnreachablePlan",
]


class JacompError(Exception):
    """Base class of all jacomp errors."""


class FrameNotFound(JacompError, KeyError):
    """A frame name that the robot model does not have; the message lists the model's frames."""

    def __init__(self, name: str, frames: Iterable[str], *, robot: str = "the model") -> None:
        self.name = name
        self.frames = tuple(frames)
        super().__init__(f"unknown frame {name!r} in {robot}; its frames are: {', '.join(self.frames)}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


class InvalidAxes(JacompError, ValueError):
    """An axes selection other than a non-empty, repetition-free combination of x, y and z."""


class ShapeMismatch(JacompError, ValueError):
    """An array of the wrong size or shape ("expected N, got M")."""


class NonFiniteValue(JacompError, ValueError):
    """NaN or Inf in an input, or in a result that would be sent to a robot."""


class InvalidParameter(JacompError, ValueError):
    """A parameter outside its valid range or choices (sample period T, SR weighting k, limits...)."""


class InvalidGain(InvalidParameter):
    """A gain that is not positive (Gamma_P, Gamma_D, K_P, K_D)."""


class InvalidBracket(InvalidParameter):
    """A bisection interval [low, high] that does not bracket the change it looks for (an
    oscillation onset, the largest stable Γ_P); the message says which bound to move."""


class InvalidTaskSet(JacompError, ValueError):
    """Tasks and constraints that cannot be stacked: none, objects that are not tasks, another
    robot's tasks, more rows than joints (m > n, Sec. II), or a malformed task specification."""


class JointLimitExceeded(JacompError, ValueError):
    """A command outside a joint's URDF limit (``jacomp.limits.JointLimits(policy="raise")``)."""

    def __init__(
        self,
        joint: str,
        kind: Literal["position", "velocity", "reference position"],
        value: float,
        limit: float,
    ) -> None:
        self.joint, self.kind, self.value, self.limit = joint, kind, value, limit
        unit = "rad" if kind.endswith("position") else "rad/s"
        super().__init__(
            f"joint {joint!r}: the command's {kind} {value:.6g} {unit} is beyond its limit {limit:.6g} "
            f"{unit}; nothing was sent and Δq is unchanged (policy 'scale' scales the correction instead)"
        )


class SingularJacobian(JacompError, ArithmeticError):
    """J J^T is singular or too badly conditioned for the pseudoinverse, eq. (2).

    ``condition`` is the estimated condition number of J J^T (inf when singular); ``limit`` the
    bound it broke. The condition number of J itself is its square root.
    """

    def __init__(self, condition: float, limit: float) -> None:
        self.condition = condition
        self.limit = limit
        super().__init__(
            f"the stacked Jacobian is singular or badly conditioned: cond(J J^T) = "
            f"{condition:.3g} exceeds the limit {limit:.3g}; move away from the singularity, "
            f"drop task rows, or use the SR-inverse (eq. 16)"
        )


class UnreachablePlan(JacompError):
    """A walking plan the robot's kinematics cannot realise (the whole-body IK's residual)."""


class RobotModelError(JacompError):
    """A robot description (URDF, description file) that is missing, malformed or unsupported."""


class GaitNotFound(JacompError, KeyError):
    """A gait name that a step database does not have; the message lists the database's gaits."""

    def __init__(self, name: str, gaits: Iterable[str], *, database: str) -> None:
        self.name = name
        self.gaits = tuple(gaits)
        super().__init__(f"no gait {name!r} in {database}; it has: {', '.join(self.gaits)}")

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


class DatabaseFormatError(JacompError, ValueError):
    """A folder that is not a step database, or whose index cannot be read; the message names it."""


class TrajectoryFormatError(JacompError, ValueError):
    """A trajectory file that cannot be used; the message names the file, line and column."""

    def __init__(
        self, path: str, message: str, *, line: int | None = None, column: str | None = None
    ) -> None:
        self.path, self.line, self.column = path, line, column
        where = (
            path
            + (f", line {line}" if line is not None else "")
            + (f", column {column!r}" if column is not None else "")
        )
        super().__init__(f"{where}: {message}")


class ConfigError(JacompError, ValueError):
    """A campaign configuration that cannot be used; the message names the file and the key and,
    where there is a choice, lists the valid ones."""

    def __init__(self, path: str, key: str, message: str) -> None:
        self.path, self.key = path, key
        super().__init__(f"{path}: {key}: {message}" if key else f"{path}: {message}")


class CampaignMismatch(JacompError):
    """An output folder that holds the results of a different campaign configuration."""


class ResultsFormatError(JacompError, ValueError):
    """A results file that cannot be read; the message names the file and the line."""

    def __init__(self, path: str, line: int, message: str) -> None:
        self.path, self.line = path, line
        super().__init__(f"{path}, line {line}: {message}")
