"""The scan-log CSV of issue 14 (item 5): round trip, beam layout, no-return rule, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.core.scan_log import beam_angles, read_scan_log, write_scan_log
from airis.errors import InputError


def _log(rng, t=6, n=9):
    times = np.cumsum(rng.uniform(0.05, 0.15, t))
    odom = rng.normal(size=(t, 3))
    ranges = rng.uniform(0.03, 5.5, (t, n))
    return times, odom, ranges


def test_round_trip_exact(tmp_path):
    t, odom, r = _log(np.random.default_rng(0))
    r[1, 2] = np.inf
    p = write_scan_log(tmp_path / "s.csv", t, odom, r)
    log = read_scan_log(p)
    np.testing.assert_array_equal(log.t, t)
    np.testing.assert_array_equal(log.odom, odom)
    np.testing.assert_array_equal(log.ranges, r)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["s.csv"]


def test_angles_counter_clockwise_even():
    a = beam_angles(667)
    assert a[0] == pytest.approx(-math.radians(120)) and a[-1] == pytest.approx(math.radians(120))
    np.testing.assert_allclose(np.diff(a), math.radians(240) / 666, rtol=1e-12)


def test_fov_parameter(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("t,odom_x,odom_y,odom_yaw,r_0,r_1,r_2\n0,0,0,0,1,1,1\n")
    log = read_scan_log(p, fov=math.radians(180))
    np.testing.assert_allclose(log.angles, [-math.pi / 2, 0.0, math.pi / 2])


def test_no_return_rule(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text(
        "t,odom_x,odom_y,odom_yaw,r_0,r_1,r_2,r_3,r_4,r_5,r_6\n"
        "0,0,0,0,0.019,0.02,5.6,5.61,nan,inf,-1\n\n"
    )
    r = read_scan_log(p).ranges[0]
    assert r[1] == 0.02 and r[2] == 5.6
    assert np.isinf(r[[0, 3, 4, 5, 6]]).all() and (r[[0, 3, 4, 5, 6]] > 0).all()


H = "t,odom_x,odom_y,odom_yaw,r_0,r_1\n"


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("0,0,0,0,1,1\n", 1, "header"),
        ("t,odom_x,odom_y,odom_yaw,r_0,r_2\n0,0,0,0,1,1\n", 1, "header"),
        ("t,x,y,yaw,r_0,r_1\n0,0,0,0,1,1\n", 1, "header"),
        (H + "0,0,0,0,1,1\n0.1,0,0,0,1\n", 3, "ragged"),
        (H + "0,0,0,0,1,abc\n", 2, "non-numeric"),
        (H + "0,0,0,0,1,1\n0.2,0,0,0,1,1\n0.2,0,0,0,1,1\n", 4, "does not increase"),
        (H + "0,nan,0,0,1,1\n", 2, "finite"),
        (H, 1, "no scan rows"),
    ],
)
def test_errors_name_file_and_line(tmp_path, text, line, words):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        read_scan_log(p)
    msg = str(e.value)
    assert words in msg and "bad.csv" in msg and "\n" not in msg
    assert e.value.line == line


def test_missing_file(tmp_path):
    with pytest.raises(InputError):
        read_scan_log(tmp_path / "none.csv")
