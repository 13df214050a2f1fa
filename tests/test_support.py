"""Support polygons: the hull and the ZMP margin against SciPy's Qhull, and the floor contact."""

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

import jacomp as jc
from jacomp.errors import InvalidParameter
from jacomp.sim import JointPD, MujocoPlant, simulate
from jacomp.support import convex_hull, polygon_margin, sole_corners, support_margin

coordinate = st.integers(-1000, 1000).map(lambda i: i / 1000)  # a grid: no subnormal slivers
points = st.lists(st.tuples(coordinate, coordinate), min_size=3, max_size=12)


def qhull_margin(corners: np.ndarray, point: np.ndarray) -> float:
    """The margin from Qhull's facet equations: n·x + d <= 0 inside, n outward and unit."""
    equations = ConvexHull(corners).equations
    return float(-np.max(equations[:, :2] @ point + equations[:, 2]))


@settings(max_examples=200, deadline=None)
@given(points, st.tuples(coordinate, coordinate))
def test_hull_and_margin_match_qhull(corners, point):
    corners, point = np.array(corners), np.array(point)
    try:
        qhull = ConvexHull(corners)
    except Exception:  # collinear or repeated points: no area
        return
    if qhull.volume < 1e-6:
        return
    hull = convex_hull(corners)
    assert len(hull) == len(qhull.vertices)
    assert {tuple(v) for v in hull} == {tuple(corners[i]) for i in qhull.vertices}
    edges = np.roll(hull, -1, axis=0) - hull
    following = np.roll(edges, -1, axis=0)
    assert np.all(edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0] > 0)  # counter-clockwise
    assert polygon_margin(corners, point) == pytest.approx(qhull_margin(corners, point), abs=1e-12)


def test_margin_of_a_rectangle_is_the_distance_to_its_nearest_edge():
    rectangle = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]])
    assert polygon_margin(rectangle, np.array([0.05, 0.03])) == pytest.approx(0.03)
    assert polygon_margin(rectangle, np.array([0.25, 0.05])) == pytest.approx(-0.05)
    assert math.isnan(polygon_margin(rectangle, np.array([np.nan, 0.0])))
    with pytest.raises(InvalidParameter, match="span no area"):
        convex_hull(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))


def test_support_margin_of_two_soles_spans_both():
    robot = jc.load_robot("talos")
    length, width = robot.sole_size
    left = pin.SE3(np.eye(3), np.array([0.0, 0.1, 0.0]))
    right = pin.SE3(np.eye(3), np.array([0.0, -0.1, 0.0]))
    between = np.array([0.0, 0.0])
    assert support_margin(robot, [left], between) == pytest.approx(-(0.1 - width / 2))
    assert support_margin(robot, [left, right], between) == pytest.approx(length / 2)
    assert support_margin(robot, [], between) == -math.inf
    corners = sole_corners(robot, left)
    assert corners.shape == (4, 3) and np.ptp(corners[:, 0]) == pytest.approx(length)


def test_a_standing_robot_stands_on_both_soles_with_its_weight():
    robot = jc.load_robot("talos")
    plant = MujocoPlant(robot)
    simulate(plant, JointPD(robot), None, q_t=robot.joints(robot.q0), duration=0.5, T=plant.timestep)
    contact = plant.ground_contact()
    weight = float(plant.model.body_mass.sum() * 9.81)
    assert contact.soles == {"left_sole", "right_sole"}
    assert contact.force == pytest.approx(weight, rel=0.02)
    assert abs(contact.cop[1]) < 0.02  # between the feet
    assert not plant.feet_touch()
