"""Walking compensation: Jacobi Compensation of a precalculated walk from the robot's sensors."""

from .compensator import WalkCorrection, WalkingCompensator
from .estimator import GroundTruth, RobotState, StateEstimator
from .feedback import FEEDBACKS, Feedback, FeedbackGains, FeedbackLaw, Reference
from .plan import WalkPlan

__all__ = [
    "FEEDBACKS",
    "Feedback",
    "FeedbackGains",
    "FeedbackLaw",
    "GroundTruth",
    "Reference",
    "RobotState",
    "StateEstimator",
    "WalkCorrection",
    "WalkPlan",
    "WalkingCompensator",
]
