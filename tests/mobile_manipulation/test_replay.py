"""The self-contained HTML replay: embedded data round-trips, box corners are right."""

import json
import re

import numpy as np
import pytest

from airis.mobile_manipulation.replay import box_corners, write_replay


def test_box_corners_are_the_moved_box():
    T = np.eye(4)
    T[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    T[:3, 3] = [1, 2, 3]
    c = box_corners(T, np.array([0, 0, 0]), np.array([1, 2, 3]))
    local = np.array([[(i >> 2) & 1, 2 * ((i >> 1) & 1), 3 * (i & 1)] for i in range(8)])
    np.testing.assert_allclose(c, local @ T[:3, :3].T + T[:3, 3])
    assert box_corners(np.stack([T, T]), np.zeros(3), np.ones(3)).shape == (2, 8, 3)


def test_replay_is_self_contained_and_carries_the_frames(tmp_path):
    t = np.linspace(0, 10, 1001)
    chain = np.zeros((1001, 3, 3))
    chain[:, 1, 2] = 1.0
    chain[:, 2] = np.c_[np.cos(t), np.sin(t), np.ones_like(t)]
    box = box_corners(np.tile(np.eye(4), (1001, 1, 1)), -np.ones(3) * 0.2, np.ones(3) * 0.2)
    out = write_replay(tmp_path / "r.html", t, chain, boxes=[(box, "#f00")],
                       paths=[(chain[:, 2], "#00f")], title="a <b>", max_frames=50)  # fmt: skip
    text = out.read_text()
    assert "<script src" not in text and "http" not in text  # nothing fetched
    assert "a &lt;b&gt;" in text
    data = json.loads(re.search(r"const D = (\{.*?\});\n", text).group(1))
    assert len(data["t"]) == 50 and data["t"][0] == 0 and data["t"][-1] == 10
    np.testing.assert_allclose(data["chain"][-1], chain[-1], atol=1e-4)
    assert len(data["boxes"][0]["corners"]) == 50 and len(data["paths"][0]["points"]) == 1001


def test_replay_rejects_bad_shapes(tmp_path):
    with pytest.raises(ValueError):
        write_replay(tmp_path / "r.html", np.zeros(3), np.zeros((2, 3, 3)))
