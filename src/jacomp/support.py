"""Support polygons: sole rectangles on the ground and signed distances (ZMP margins)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from .errors import InvalidParameter, RobotModelError
from .models.robot import Robot

__all__ = ["convex_hull", "polygon_margin", "sole_corners", "support_margin"]


def sole_corners(robot: Robot, placement: pin.SE3) -> NDArray[np.float64]:
    """World corners (4, 3) of the sole rectangle of ``robot`` centred on a sole frame."""
    if robot.sole_size is None:
        raise RobotModelError(f"{robot.name}'s description gives no [soles] length and width")
    length, width = robot.sole_size
    local = np.array([[sx * length / 2, sy * width / 2, 0.0] for sx in (1, -1) for sy in (1, -1)])
    return local @ placement.rotation.T + placement.translation


def polygon_margin(points: NDArray[np.float64], point: NDArray[np.float64]) -> float:
    """Signed distance (m) of ``point`` (2,) to the edge lines of the convex hull of ``points``.

    Positive inside (the distance to the nearest edge), negative outside. The hull is Andrew's
    monotone chain: for the handful of sole corners it is much cheaper than Qhull, and this runs
    at every logged sample.
    """
    hull = convex_hull(np.asarray(points, dtype=float)[:, :2])
    edges = np.roll(hull, -1, axis=0) - hull
    normals = np.column_stack([edges[:, 1], -edges[:, 0]]) / np.hypot(edges[:, 0], edges[:, 1])[:, None]
    return float(-np.max(np.einsum("ij,ij->i", normals, np.asarray(point)[:2] - hull)))


def convex_hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Vertices (k, 2) of the convex hull of ``points`` (n, 2), counter-clockwise; `InvalidParameter`
    when they span no area."""
    ordered = sorted(map(tuple, points))
    cross = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])  # noqa: E731

    def chain(sequence):
        result: list[tuple[float, float]] = []
        for p in sequence:
            while len(result) >= 2 and cross(result[-2], result[-1], p) <= 0:
                result.pop()
            result.append(p)
        return result[:-1]

    hull = chain(ordered) + chain(reversed(ordered))
    if len(hull) < 3:
        raise InvalidParameter(f"the support points span no area: {np.asarray(points).tolist()}")
    return np.array(hull)


def support_margin(robot: Robot, soles: Iterable[pin.SE3], zmp: NDArray[np.float64]) -> float:
    """ZMP margin (m) in the support polygon of the given sole placements (those on the ground)."""
    soles = list(soles)
    if not soles:
        return -np.inf
    return polygon_margin(np.vstack([sole_corners(robot, s) for s in soles]), zmp)
