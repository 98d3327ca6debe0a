"""Collision checking via coal against hand-built geometry facts."""

import numpy as np
import pytest

from airis.core.robot import example_robot_urdf
from airis.errors import InputError
from airis.placement.cell import default_cell, load_cell
from airis.placement.collision import Box, CollisionChecker, Plane, table_box


@pytest.fixture(scope="module")
def checker():
    return CollisionChecker.from_urdf(example_robot_urdf("ur3"), [table_box()])


def test_upright_arm_above_table_is_free(checker):
    q = np.array([[0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0]])
    assert not checker.in_collision(q, [0.0, 0.0, 0.0])[0]


def test_arm_swung_into_table_collides(checker):
    # shoulder lift +0.5 rad tilts the stretched arm below the base plane
    q = np.array([[0.0, 0.5, 0.0, 0.0, 0.0, 0.0]])
    hit = checker.first_collision(q, [0.0, 0.0, 0.0])
    assert hit is not None and hit.second == "obstacle:table"
    # ... but not when the base is high above the table
    assert not checker.in_collision(q, [0.0, 0.0, 1.0])[0]


def test_folded_elbow_self_collides_without_environment():
    c = CollisionChecker.from_urdf(example_robot_urdf("ur3"), [], environment=False)
    q = np.array([[0.0, -np.pi / 2, 3.0, 0.0, 0.0, 0.0]])
    hit = c.first_collision(q, [0.0, 0.0, 2.0])
    assert hit is not None and not hit.second.startswith("obstacle")


def test_no_adjacent_pairs_and_mount_excluded(checker):
    pairs = checker.pair_names
    assert ("base_link_0", "shoulder_link_0") not in pairs
    assert all(not (a.startswith("base_link") and b.startswith("obstacle")) for a, b in pairs)
    assert checker.mount_link == "base_link"


def test_batch_matches_single(checker):
    rng = np.random.default_rng(0)
    q = rng.uniform(-np.pi, np.pi, (50, 6))
    batch = checker.in_collision(q, [0.0, 0.0, 0.05])
    single = [checker.in_collision(qi[None], [0.0, 0.0, 0.05])[0] for qi in q]
    assert batch.tolist() == single
    assert 0 < batch.sum() < 50


def test_box_contains_and_base_inside(checker):
    assert checker.base_inside([0, 0, -0.01]) == "table"
    assert checker.base_inside([0, 0, 0.0]) is None
    b = Box("b", [0, 0, 0], [1, 2, 3])
    assert b.contains(np.array([[0.4, 0.9, 1.4], [0.6, 0, 0]])).tolist() == [True, False]
    p = Plane("floor", [0, 0, 1], 0.0)
    assert p.contains(np.array([[0, 0, -1], [0, 0, 1]])).tolist() == [True, False]


def test_plane_obstacle_collides_like_the_table():
    c = CollisionChecker.from_urdf(example_robot_urdf("ur3"), [Plane("floor", [0, 0, 1], 0.0)])
    q = np.array([[0.0, 0.5, 0.0, 0.0, 0.0, 0.0], [0.0, -np.pi / 2, 0, -np.pi / 2, 0, 0]])
    assert c.in_collision(q, [0, 0, 0]).tolist() == [True, False]


def test_cell_yaml(tmp_path):
    f = tmp_path / "cell.yaml"
    f.write_text(
        "boxes:\n  - {name: table, center: [0, 0, -0.05], size: [2, 2, 0.1]}\n"
        "  - {name: post, center: [0.3, 0, 0.2], size: [0.05, 0.05, 0.4]}\n"
    )
    cell = load_cell(f)
    assert [o.name for o in cell.obstacles] == ["table", "post"]
    assert default_cell().obstacles[0].contains(np.array([[0, 0, -0.01]]))[0]


@pytest.mark.parametrize(
    "text, match",
    [
        ("boxes: [{name: t, center: [0, 0], size: [1, 1, 1]}]", "boxes\\[0\\]"),
        ("boxes: [{center: [0, 0, 0], size: [1, 1, 1]}]", "missing field"),
        ("boxes: [{name: t, center: [0, 0, 0], size: [1, -1, 1]}]", "positive"),
        ("walls: []", "unknown key"),
        ("boxes: [", "invalid YAML"),
    ],
)
def test_cell_yaml_errors(tmp_path, text, match):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(InputError, match=match) as e:
        load_cell(f)
    assert "bad.yaml" in str(e.value)


def _write_cube_stl(path, half: float) -> None:
    """An ASCII STL cube of half-size ``half`` centred at the origin (12 triangles)."""
    v = np.array([[x, y, z] for x in (-half, half) for y in (-half, half) for z in (-half, half)])
    faces = [
        (0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
        (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3),
    ]  # fmt: skip
    lines = ["solid cube"]
    for f in faces:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {a} {b} {c}" for a, b, c in v[list(f)]]
        lines += ["endloop", "endfacet"]
    lines.append("endsolid cube")
    path.write_text("\n".join(lines) + "\n")


def test_mesh_obstacle_from_cell_file(tmp_path):
    _write_cube_stl(tmp_path / "cube.stl", 0.05)
    (tmp_path / "cell.yaml").write_text(
        "boxes: []\nmeshes:\n  - {name: block, file: cube.stl, position: [0.0, 0.0, 1.0]}\n"
    )
    cell = load_cell(tmp_path / "cell.yaml")
    c = CollisionChecker.from_urdf(example_robot_urdf("ur3"), cell.obstacles)
    up = np.array([[0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0]])  # arm pointing up
    # tool0 of the upright arm is ~0.69 m above the base: base at z = 0.35 puts the wrist
    # into the block at z = 1.0; base at z = 0 keeps it 0.2 m below.
    hit = c.first_collision(up, [0.0, 0.0, 0.35])
    assert hit is not None and hit.second == "obstacle:block"
    assert c.first_collision(up, [0.0, 0.0, 0.0]) is None


def test_disabled_ur_pairs_never_touch():
    """The SRDF's 'Never' pairs stay apart over random configurations within the limits."""
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    from airis.core.robot import collision_exclusions_srdf, mesh_package_dirs

    urdf = example_robot_urdf("ur3")
    model = pin.buildModelFromUrdf(str(urdf))
    geom = pin.buildGeomFromUrdf(
        model, str(urdf), pin.GeometryType.COLLISION, package_dirs=mesh_package_dirs(urdf)
    )
    names = [g.name for g in geom.geometryObjects]
    srdf = ET.parse(collision_exclusions_srdf("ur3")).getroot()
    pairs = [
        (e.get("link1") + "_0", e.get("link2") + "_0") for e in srdf.iter("disable_collisions")
    ]
    assert pairs
    for a, b in pairs:
        geom.addCollisionPair(pin.CollisionPair(names.index(a), names.index(b)))
    data, gdata = model.createData(), pin.GeometryData(geom)
    rng = np.random.default_rng(7)
    q = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit, (20000, 6))
    for qi in q:
        assert not pin.computeCollisions(model, data, geom, gdata, qi, True)


def test_mount_link_checked_against_obstacles_but_may_rest_on_the_table():
    post = Box("post", [0.33, 0.0, 0.1], [0.04, 0.04, 0.2])  # 1-5 cm from the base axis
    c = CollisionChecker.from_urdf(example_robot_urdf("ur3"), [table_box(), post])
    assert c.mount_collision([0.3, 0.0, 0.0]) == "post"
    assert c.mount_collision([0.0, 0.0, 0.0]) is None  # on the table top: allowed
    assert c.mount_collision([0.0, 0.0, -0.05]) == "table"  # sunk into the table
