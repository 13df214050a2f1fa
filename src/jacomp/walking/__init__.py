"""Walking compensation: Jacobi Compensation of a precalculated walk from the robot's sensors."""

from .compensator import CONSTRAINT_GAIN, WalkCorrection, WalkingCompensator
from .estimator import GroundTruth, RobotState, StateEstimator
from .feedback import (
    DEFAULT_FEEDBACK,
    FEEDBACKS,
    Feedback,
    FeedbackGains,
    FeedbackLaw,
    GainWarning,
    Phase,
    Reference,
    default_feedback,
)
from .foot_damping import FootDamping
from .plan import WalkPlan
from .stepping import StepAdjustment, SwingOffset, capture_adjustment

__all__ = [
    "CONSTRAINT_GAIN",
    "DEFAULT_FEEDBACK",
    "FEEDBACKS",
    "Feedback",
    "FeedbackGains",
    "FeedbackLaw",
    "FootDamping",
    "GainWarning",
    "GroundTruth",
    "Phase",
    "Reference",
    "RobotState",
    "StateEstimator",
    "StepAdjustment",
    "SwingOffset",
    "WalkCorrection",
    "WalkPlan",
    "WalkingCompensator",
    "capture_adjustment",
    "default_feedback",
]
