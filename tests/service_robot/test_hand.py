"""Tests of airis.service_robot.hand (paper 03, Sec. 2.1.3, ERRATA 03).

References: the joint counts of Sec. 2.1.3 (2 + 3 + 3 + 4 + 4 = 16), the paper's closing
order, the can's surface equation, dense point sampling of every link (no penetration,
computed apart from the model's segment distance) and the tendon coupling in free closing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airis.errors import InfeasibleError, InputError
from airis.service_robot.hand import (
    CLOSING_ORDER,
    FINGERS,
    MAX_PAYLOAD,
    N_JOINTS,
    Finger,
    grasp,
)


@pytest.fixture(scope="module")
def can_grasp():
    return grasp(0.033, payload=0.35)


def test_joint_counts():
    assert [f.n_joints for f in FINGERS] == [2, 3, 3, 4, 4]
    assert N_JOINTS == 16  # ERRATA 03: 16, not the printed seventeen
    assert len(FINGERS) == 5  # one servo per finger


def test_closing_order(can_grasp):
    assert can_grasp.order == CLOSING_ORDER == ("thumb", "index", "middle", "ring", "little")
    assert [f.name for f in FINGERS] == list(CLOSING_ORDER)
    rank = {name: i for i, name in enumerate(CLOSING_ORDER)}
    fingers = [rank[c.finger] for c in can_grasp.contacts]
    assert fingers == sorted(fingers)  # each finger closes after the previous one
    assert [c.step for c in can_grasp.contacts] == list(range(len(can_grasp.contacts)))
    assert can_grasp.contacts[0].finger == "thumb"


def test_can_grasp_succeeds(can_grasp):
    assert can_grasp.success
    assert can_grasp.joint_angles.shape == (16,)
    assert {c.finger for c in can_grasp.contacts} == set(CLOSING_ORDER)
    assert can_grasp.excursions.shape == (5,) and np.all(can_grasp.excursions > 0.0)


def split(angles):
    out, i = [], 0
    for f in FINGERS:
        out.append(angles[i : i + f.n_joints])
        i += f.n_joints
    return out


@pytest.mark.parametrize("radius", [0.025, 0.033, 0.045])
def test_contacts_on_surface_and_no_penetration(radius):
    g = grasp(radius)
    centre = np.array([0.0, -radius])
    for c in g.contacts:
        assert abs(np.linalg.norm(c.point - centre) - radius) < 1e-9
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    for f, th in zip(FINGERS, split(g.joint_angles), strict=True):
        assert np.all(th >= 0.0) and np.all(th <= f.joint_limit + 1e-15)
        # forward kinematics written out here, apart from Finger.points
        x, y, phi = f.base_offset, 0.0, 0.0
        for length, t in zip(f.lengths, th, strict=True):
            phi -= t
            x2, y2 = x + length * math.cos(phi), y + length * math.sin(phi)
            pts = np.hstack([x + s * (x2 - x), y + s * (y2 - y)])
            assert np.linalg.norm(pts - centre, axis=1).min() >= radius - 1e-9
            x, y = x2, y2


def test_blocked_links_stop_and_distal_joints_keep_closing():
    g = grasp(0.033)
    for f, th in zip(FINGERS, split(g.joint_angles), strict=True):
        links = [c.link for c in g.contacts if c.finger == f.name]
        assert links == sorted(links) and len(set(links)) == len(links)
        assert links[-1] == f.n_joints - 1 or np.all(th[links[-1] + 1 :] >= f.joint_limit - 1e-9)


def test_free_closing_follows_tendon_coupling():
    """A can too small to touch: every joint turns by c_j · s until it meets its limit."""
    g = grasp(0.004)
    assert not g.success and not g.contacts
    for f, th, s in zip(FINGERS, split(g.joint_angles), g.excursions, strict=True):
        expected = np.minimum(np.array(f.coupling) * s, f.joint_limit)
        assert np.allclose(th, expected, atol=1e-12)
        assert th.max() == pytest.approx(f.joint_limit)


def test_large_can_fails():
    assert not grasp(0.1).success  # the fingers cannot wrap past its equator


def test_payload():
    assert grasp(0.033, payload=MAX_PAYLOAD).success
    with pytest.raises(InfeasibleError) as err:
        grasp(0.033, payload=0.41)
    assert err.value.reason == "payload"


@pytest.mark.parametrize("kwargs", [{"can_radius": 0.0}, {"can_radius": float("nan")}])
def test_bad_radius(kwargs):
    with pytest.raises(InputError):
        grasp(**kwargs)


def test_bad_payload_and_finger():
    with pytest.raises(InputError):
        grasp(0.03, payload=-0.1)
    with pytest.raises(InputError):
        Finger("x", (0.03, -0.01), 0.01, (1.0, 1.0))
    with pytest.raises(InputError):
        Finger("x", (0.03, 0.02), 0.01, (1.0,))
