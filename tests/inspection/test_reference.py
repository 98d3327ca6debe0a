"""Generated reference paths on hand-made L- and T-shaped corridors, against lane
coordinates computed by hand (width/2 - guard rail - res/2 from the axis, right of travel in
the y-up map frame), and against the rasterised corridor's guard-rail band."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import distance_transform_edt

from airis.errors import InputError
from airis.inspection.reference import Axis, corridor_graph, foot_point, reference_path

GR, RES = 0.5, 0.05
# lane offsets from the axis for widths 4, 3 and 5 m
O4, O3, O5 = 2 - GR - RES / 2, 1.5 - GR - RES / 2, 2.5 - GR - RES / 2  # 1.475, 0.975, 1.975

L_AXES = [Axis((0, 0), (20, 0), 4.0), Axis((20, 0), (20, 20), 3.0)]
T_AXES = [Axis((0, 0), (40, 0), 5.0), Axis((20, 0), (20, 20), 3.0)]


def _close(a, b):
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)


def _ref(axes, s, g, traffic="right"):
    return reference_path(axes, s, g, traffic=traffic, guard_rail=GR, resolution=RES)


def test_straight_corridor_east_south_west_north():
    axes = [Axis((0, 0), (30, 0), 4.0)]
    east = _ref(axes, (2, 0.5), (28, 0.5))
    west = _ref(axes, (28, 0.5), (2, 0.5))
    _close(east, [[2, 0.5], [2, -O4], [28, -O4], [28, 0.5]])
    _close(west, [[28, 0.5], [28, O4], [2, O4], [2, 0.5]])
    _close(_ref(axes, (2, 0.5), (28, 0.5), "left")[1:3], west[2:0:-1])


def test_l_corridor_hand_computed():
    s, g = (5.0, 3.0), (23.0, 15.0)
    right = _ref(L_AXES, s, g)
    left = _ref(L_AXES, s, g, "left")
    # east along y = -1.475, left turn at the outer corner, north along x = 20.975
    _close(right, [s, [5, -O4], [20 + O3, -O4], [20 + O3, 15], g])
    _close(left, [s, [5, O4], [20 - O3, O4], [20 - O3, 15], g])
    # the lanes mirror each other through the axis polyline (5, 0), (20, 0), (20, 15)
    axis_pts = np.array([[5, 0], [20, 0], [20, 15]])
    _close(right[1:-1] + left[1:-1], 2 * axis_pts)
    # the way back on the right is the way there on the left
    back = _ref(L_AXES, g, s)
    _close(back[1:-1], left[-2:0:-1])


def test_t_corridor_hand_computed():
    # start and goal on the spine, on either side of the junction: one straight lane
    r = _ref(T_AXES, (5, -4), (36, 4))
    _close(r, [[5, -4], [5, -O5], [36, -O5], [36, 4]])
    # spine to branch: left turn; branch to spine: right turn at the inner corner
    r = _ref(T_AXES, (5, -4), (17, 15))
    _close(r, [[5, -4], [5, -O5], [20 + O3, -O5], [20 + O3, 15], [17, 15]])
    r = _ref(T_AXES, (17, 15), (5, -4))
    _close(r, [[17, 15], [20 - O3, 15], [20 - O3, O5], [5, O5], [5, -4]])
    left = _ref(T_AXES, (17, 15), (5, -4), "left")
    _close(left[1:-1] + r[1:-1], 2 * np.array([[20, 15], [20, 0], [5, 0]]))
    # across the junction and back along the spine to the east
    r = _ref(T_AXES, (17, 15), (35, 3))
    _close(r, [[17, 15], [20 - O3, 15], [20 - O3, -O5], [35, -O5], [35, 3]])


def test_same_segment_and_degenerate():
    axes = [Axis((0, 0), (0, 30), 3.0)]  # a vertical corridor: northbound lane on the east
    r = _ref(axes, (-2, 5), (-2, 9))
    _close(r, [[-2, 5], [O3, 5], [O3, 9], [-2, 9]])
    assert np.allclose(_ref(axes, (1, 5), (-1, 5)), [[1, 5], [-1, 5]])  # one foot


def test_lane_is_the_cell_row_next_to_the_guard_rail():
    """Rasterise a 4.1 m corridor, take the band of cells within 0.5 m of its border: the
    lane's y is the centre of the first row inside the band, on the right of travel."""
    w, res = 4.1, RES
    y_lo, y_hi = 10.0, 10.0 + w  # edges on cell boundaries
    axes = [Axis((0.0, (y_lo + y_hi) / 2), (20.0, (y_lo + y_hi) / 2), w)]
    ys = (np.arange(int(20 / res)) + 0.5) * res
    inside = (ys > y_lo) & (ys < y_hi)
    edt = distance_transform_edt(np.pad(inside, 1))[1:-1]
    band = inside & (edt <= GR / res + 1e-9)
    first_inside = ys[inside & ~band]
    lane_e = _ref(axes, (2, 12), (18, 12))[1, 1]
    lane_w = _ref(axes, (18, 12), (2, 12))[1, 1]
    assert lane_e == pytest.approx(first_inside.min()) and lane_w == pytest.approx(
        first_inside.max()
    )


def test_graph_splits_at_junctions_and_must_be_a_tree():
    g = corridor_graph(T_AXES)
    assert sorted(g.nodes) == [(0, 0), (20, 0), (20, 20), (40, 0)]
    assert g.edges[(0, 0), (20, 0)]["width"] == 5.0 and g.edges[(20, 0), (20, 20)]["axis"] == 1
    # a crossing splits both axes
    g = corridor_graph([Axis((0, 0), (10, 0), 3), Axis((5, -5), (5, 5), 3)])
    assert g.degree[(5, 0)] == 4
    assert foot_point(g, (7, 1)).xy == (7.0, 0.0)
    square = [Axis((0, 0), (10, 0), 3), Axis((10, 0), (10, 10), 3), Axis((10, 10), (0, 10), 3),
              Axis((0, 10), (0, 0), 3)]  # fmt: skip
    with pytest.raises(ValueError, match="has a cycle"):
        corridor_graph(square)
    with pytest.raises(ValueError, match="not connected"):
        corridor_graph([Axis((0, 0), (10, 0), 3), Axis((0, 5), (10, 5), 3)])
    with pytest.raises(ValueError, match="overlap"):
        corridor_graph([Axis((0, 0), (10, 0), 3), Axis((5, 0), (15, 0), 3)])


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [({"traffic": "middle"}, "traffic"), ({"guard_rail": 2.0}, "too narrow")],
)
def test_bad_arguments(kwargs, words):
    with pytest.raises((ValueError, InputError), match=words):
        reference_path(L_AXES, (5, 3), (23, 15), **kwargs)


def test_axis_validation():
    with pytest.raises(ValueError, match="horizontal or vertical"):
        Axis((0, 0), (3, 4), 3.0)
    with pytest.raises(ValueError, match="width"):
        Axis((0, 0), (3, 0), 0.0)
    assert Axis((0, 0), (3, 0), 2).rectangle(0.5, 1.0).tolist() == [
        [-0.5, -1.0], [4.0, -1.0], [4.0, 1.0], [-0.5, 1.0]
    ]  # fmt: skip
