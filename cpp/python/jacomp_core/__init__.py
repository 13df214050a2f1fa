"""jacomp_core: the C++ core of jacomp (Jacobi Compensation on Pinocchio), its Python bindings.

``jacomp.Compensator(..., backend="core")`` uses it behind the usual Python API; this module is
the thin layer below, one binding per C++ header (docs/core.md). ``cmake_dir()`` is where the
installed CMake package is, for ``find_package(jacomp)`` from C++; ``bin_dir()`` has the C++
benchmark.
"""

from __future__ import annotations

from pathlib import Path

import pinocchio

from ._core import (
    MAX_MAGNITUDE,
    QUATERNION_TOLERANCE,
    BoundForm,
    Compensator,
    ComTask,
    Constraint,
    Failure,
    Feed,
    FrameTask,
    Inverse,
    JointLimits,
    LimitKind,
    LimitPolicy,
    LyapunovLimiter,
    ManipulabilityDamping,
    Model,
    PseudoInverse,
    SelectivelyDampedLS,
    SigmaMinDamping,
    SRInverse,
    Status,
    Task,
    model_from_file,
    model_from_string,
)

__all__ = [
    "MAX_MAGNITUDE",
    "QUATERNION_TOLERANCE",
    "BoundForm",
    "ComTask",
    "Compensator",
    "Constraint",
    "Failure",
    "Feed",
    "FrameTask",
    "Inverse",
    "JointLimits",
    "LimitKind",
    "LimitPolicy",
    "LyapunovLimiter",
    "ManipulabilityDamping",
    "Model",
    "PseudoInverse",
    "SRInverse",
    "SelectivelyDampedLS",
    "SigmaMinDamping",
    "Status",
    "Task",
    "bin_dir",
    "cmake_dir",
    "model_from_file",
    "model_from_pinocchio",
    "model_from_string",
]


def model_from_pinocchio(model: pinocchio.Model) -> Model:
    """The core's copy of a Pinocchio model, through Pinocchio's own text serialization."""
    return model_from_string(model.saveToString())


def bin_dir() -> Path:
    """The folder of the C++ benchmark ``jacomp_bench_step`` (benchmarks/step.py runs it)."""
    return Path(__file__).parent / "bin"


def cmake_dir() -> Path:
    """The folder of ``jacompConfig.cmake``: pass it as ``-Djacomp_DIR=...`` to CMake."""
    return Path(__file__).parent / "lib" / "cmake" / "jacomp"
