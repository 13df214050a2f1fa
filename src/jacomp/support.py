"""Support polygons: sole rectangles on the ground and signed distances (ZMP margins)."""

from __future__ import annotations

import functools
import math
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
    return _local_corners(*robot.sole_size) @ placement.rotation.T + placement.translation


@functools.lru_cache(maxsize=16)
def _local_corners(length: float, width: float) -> NDArray[np.float64]:
    """The corners (4, 3) of a sole rectangle in its own frame (read-only: shared)."""
    corners = np.array([[sx * length / 2, sy * width / 2, 0.0] for sx in (1, -1) for sy in (1, -1)])
    corners.flags.writeable = False
    return corners


def polygon_margin(points: NDArray[np.float64], point: NDArray[np.float64]) -> float:
    """Signed distance (m) of ``point`` (2,) to the edge lines of the convex hull of ``points``.

    Positive inside (the distance to the nearest edge), negative outside. The hull is Andrew's
    monotone chain, in plain Python on the handful of sole corners: much cheaper than Qhull or
    NumPy on a few points, and this runs at every logged sample.
    """
    hull = _hull(points)
    px, py = float(point[0]), float(point[1])
    if not (math.isfinite(px) and math.isfinite(py)):
        return math.nan
    outside = -math.inf  # the largest signed distance outside an edge line (outward normals)
    for (ax, ay), (bx, by) in zip(hull, hull[1:] + hull[:1]):
        ex, ey = bx - ax, by - ay
        outside = max(outside, ((px - ax) * ey - (py - ay) * ex) / math.hypot(ex, ey))
    return -outside


def convex_hull(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Vertices (k, 2) of the convex hull of ``points`` (n, 2), counter-clockwise; `InvalidParameter`
    when they span no area."""
    return np.array(_hull(points))


def _hull(points: NDArray[np.float64]) -> list[tuple[float, float]]:
    """`convex_hull` as a list of (x, y)."""
    ordered = sorted(map(tuple, np.asarray(points, dtype=float)[:, :2].tolist()))

    def chain(sequence: Iterable[tuple[float, float]]) -> list[tuple[float, float]]:
        result: list[tuple[float, float]] = []
        for p in sequence:
            while len(result) >= 2:
                (ox, oy), (ax, ay) = result[-2], result[-1]
                if (ax - ox) * (p[1] - oy) - (ay - oy) * (p[0] - ox) > 0:
                    break
                result.pop()
            result.append(p)
        return result[:-1]

    hull = chain(ordered) + chain(reversed(ordered))
    if len(hull) < 3:
        raise InvalidParameter(f"the support points span no area: {np.asarray(points).tolist()}")
    return hull


def support_margin(robot: Robot, soles: Iterable[pin.SE3], zmp: NDArray[np.float64]) -> float:
    """ZMP margin (m) in the support polygon of the given sole placements (those on the ground)."""
    soles = list(soles)
    if not soles:
        return -np.inf
    return polygon_margin(np.vstack([sole_corners(robot, s) for s in soles]), zmp)
