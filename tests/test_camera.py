"""The top-down camera's geometry: the fitted pose sees the whole map, a tilt is undone."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from eltlvis_web.camera import fit_pose, ground, straightened

sizes = st.floats(0.5, 200.0)


@settings(max_examples=examples(500))
@given(x0=st.floats(-50, 50), y0=st.floats(-50, 50), w=sizes, h=sizes, aspect=st.floats(0.3, 4.0),
       fov=st.floats(math.radians(20), math.radians(120)))
def test_the_fitted_camera_sees_every_corner_of_the_map_and_looks_at_its_middle(x0, y0, w, h, aspect, fov) -> None:
    position, look_at = fit_pose((x0, y0, x0 + w, y0 + h), aspect, fov)
    assert look_at == pytest.approx((x0 + w / 2, y0 + h / 2, 0.0))
    height = position[2]
    half_h, half_w = height * math.tan(fov / 2), height * math.tan(fov / 2) * aspect
    assert half_h >= h / 2 and half_w >= w / 2  # the whole map is in view
    assert min(half_h / (h / 2), half_w / (w / 2)) < 1.05  # and it fills the view
    assert 0 < look_at[1] - position[1] < 1e-3 * h  # north up


@settings(max_examples=examples(500))
@given(look=st.tuples(st.floats(-10, 10), st.floats(-10, 10)), tilt=st.tuples(st.floats(-5, 5), st.floats(-5, 5)),
       up=st.floats(0.5, 30))
def test_a_tilted_camera_is_put_back_straight_down_at_the_same_distance(look, tilt, up) -> None:
    position, look_at = (look[0] + tilt[0], look[1] + tilt[1], up), (*look, 0.0)
    straight = straightened(position, look_at, (0.0, 0.0, 10.0, 10.0))
    if straight is None:  # it was (nearly) straight down
        assert math.hypot(*tilt) <= 0.01 * up + 1e-3
        return
    new_position, new_look = straight
    assert new_look == look_at
    assert new_position[2] == pytest.approx(math.dist(position, look_at))  # the same zoom
    assert straightened(new_position, new_look, (0.0, 0.0, 10.0, 10.0)) is None
    assert ground(new_position, np.subtract(new_look, new_position)) == pytest.approx(look)
