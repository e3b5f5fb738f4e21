"""The rider's reading of the manoeuvre (moto_exu.multibody.reference) and the joint evaluation
of the steady-turn table's splines (moto_exu.multibody.grid_spline), each against the general
routine it replaces on the ride's fast path: FITPACK's ``RectBivariateSpline.ev``, scipy's
``CubicSpline`` and ``np.interp``, to rounding (1e-12 relative)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, RectBivariateSpline

from moto_exu.multibody.grid_spline import JointSpline
from moto_exu.multibody.reference import Reference

SPEEDS = np.linspace(20.0, 75.0, 12)  # m/s, like the rider's table
ROLLS = np.linspace(-1.2, 1.2, 13)  # rad, mirrored
ROUNDING = 1e-12


@pytest.fixture(scope="module")
def splines():
    rng = np.random.default_rng(7)
    x, y = np.meshgrid(SPEEDS, ROLLS, indexing="ij")
    fields = [np.sin(a * x / 30.0 + b * y) * 10.0 ** k for a, b, k in
              rng.uniform((0.5, 0.5, -2), (2.0, 3.0, 3), (5, 3))]
    return [RectBivariateSpline(SPEEDS, ROLLS, f, kx=3, ky=3) for f in fields]


def _scale(values: np.ndarray) -> np.ndarray:
    return np.abs(values).max(axis=0)


def test_joint_spline_at_one_speed_is_each_spline(splines):
    rolls = np.linspace(-1.1, 1.15, 41)
    expected = np.column_stack([s.ev(np.full_like(rolls, 44.3), rolls) for s in splines])
    err = np.abs(JointSpline(splines).ev(44.3, rolls) - expected) / _scale(expected)
    assert err.max() < ROUNDING


def test_joint_spline_at_scattered_points_is_each_spline(splines):
    rng = np.random.default_rng(3)
    x, y = rng.uniform(20.0, 75.0, 50), rng.uniform(-1.2, 1.2, 50)
    expected = np.column_stack([s.ev(x, y) for s in splines])
    err = np.abs(JointSpline(splines).ev(x, y) - expected) / _scale(expected)
    assert err.max() < ROUNDING


def test_joint_spline_holds_the_edges_beyond_the_grid_like_fitpack(splines):
    x, y = np.array([10.0, 80.0, 50.0, 50.0]), np.array([0.3, -0.2, -1.5, 1.6])
    expected = np.column_stack([s.ev(x, y) for s in splines])
    err = np.abs(JointSpline(splines).ev(x, y) - expected) / _scale(expected)
    assert err.max() < ROUNDING


def test_joint_spline_refuses_splines_of_other_knots(splines):
    other = RectBivariateSpline(SPEEDS[::2], ROLLS, np.zeros((6, ROLLS.size)))
    with pytest.raises(ValueError, match="knots"):
        JointSpline([*splines, other])


@pytest.fixture(scope="module")
def reference():
    """A Reference holding a curved path (the fields the path methods read)."""
    s = np.linspace(0.0, 300.0, 61)
    path = CubicSpline(s, np.column_stack([80.0 * np.sin(s / 80.0),
                                           80.0 * (1.0 - np.cos(s / 80.0)) + 0.01 * s]))
    blank = {f.name: None for f in dataclasses.fields(Reference)}
    return Reference(**{**blank, "s": np.linspace(0.0, 300.0, 1201), "path": path})


@pytest.mark.parametrize("s", (0.0, 17.3, 150.0, 299.99, 300.0))
def test_path_pieces_are_the_cubic_spline(reference, s):
    point, d1, d2 = reference.on_path(s)
    got = np.concatenate([point, d1, d2])
    expected = np.concatenate([reference.path(s, k) for k in range(3)])
    assert np.abs(got - expected).max() < ROUNDING * 100.0


def test_projection_is_the_foot_of_the_normal(reference):
    foot = 123.4
    point, d1, _ = reference.on_path(foot)
    normal = np.array([-d1[1], d1[0]]) / np.hypot(*d1)
    s = reference.project(np.array(point) + 0.8 * normal, foot - 2.0)
    assert abs(s - foot) < 1e-9


@pytest.mark.parametrize("s", (0.0, 33.33, 299.9, 300.0, 310.0))
def test_signal_columns_interpolate_like_np_interp(reference, s):
    values = np.column_stack([np.cos(reference.s / 7.0), reference.s ** 2])
    expected = [np.interp(s, reference.s, v) for v in values.T]
    assert np.allclose(reference.along(s, values), expected, rtol=ROUNDING, atol=0.0)
