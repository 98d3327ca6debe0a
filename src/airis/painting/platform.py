"""Platform planning for the nine-axis painting robot (paper 04, Wang et al., Sec. 5.1).

The UR5 rides on an xyz motion platform. Each platform stop lets the arm paint what its
workspace cylinder (radius ``radius``, Eq. 13: 727.6 mm for the UR5) covers; the
platform plan is

1. the *minimum envelope rectangle* of the target points projected onto the xy plane,
   taken along their principal axis (Eqs. 28-29, Fig. 15) — :func:`envelope_rectangle`;
2. a *circle cover* of that rectangle (Eq. 30, Fig. 16): ``n = floor(l_max / (√2 r)) + 1``
   circles per rectangle axis, each circle holding an effective cell ``l_i × h_j`` that it
   circumscribes (``l_i² + h_j² ≤ (2r)²``) — :func:`circles_per_axis`,
   :func:`circle_cover`;
3. an exhaustive search over the cell sizes ``h_j`` and the offsets ``P_x, P_y`` between
   the target rectangle and the filled area, minimising the number of points that lie
   in a non-recommended zone of the arm (Fig. 28), followed by the paper's greedy
   assignment of points to zones (Sec. 5.2) — :func:`partition`;
4. the order of the stops: a TSP from the platform origin solved by enumeration
   (Sec. 5.1.3) — :func:`stop_order`.

Frames and units: all coordinates are in the world frame of the target points, in [mm];
angles in [rad]. The rectangle's local frame has ``u`` along its length (the principal
axis) and ``v`` along its width, origin at its centre.

Choices where the paper is silent or wrong (see ERRATA "04"):

* Eq. 30 is applied to each rectangle axis separately. For the car roof's 2635 × 1959 mm
  rectangle and r = 727.6 mm it gives 3 circles along the 2635 mm side and 2 along the
  1959 mm side: six stops, as in Table 2. ``h`` are the cell sizes across the short side
  (``h_1 = 1959 / 2 ≈ 980`` mm, the paper's optimum); the cells along the long side all
  get the largest length the circle allows, ``l = sqrt(4r² − max(h)²)`` (with the
  paper's r = 727 mm and h = 980 mm this is the 1074 mm row spacing of Table 2).
* The exhaustive search runs on a grid of step ``step`` [mm] that always contains the
  equal split and the centred offsets; ties are broken towards equal cells and centred
  offsets. Stops left without points after the greedy assignment are dropped.
* The paper's "Halton distance" for the platform TSP is undefined (ERRATA). We offer
  Euclidean (default), Manhattan (axes driven one after another) and Chebyshev (axes
  driven at once at equal speed), and optimise the stated metric exactly. The paper's
  reported order C1 C2 C3 C6 C5 C4 is not optimal under any of them.
* The paper's platform tour starts and returns to the origin (``closed=True``); the
  default here is an open path from ``start`` (the platform need not return).
"""

from __future__ import annotations

import itertools
import logging
import math
from collections.abc import Callable
from typing import Literal, NamedTuple

import numpy as np

from airis.errors import InfeasibleError, InputError

__all__ = [
    "PAPER_STOP_SEQUENCE",
    "TABLE2_CENTRES_XY",
    "CircleCover",
    "Metric",
    "Order",
    "Partition",
    "PrincipalAxis",
    "Rectangle",
    "assign_zones",
    "circle_cover",
    "circles_per_axis",
    "envelope_rectangle",
    "partition",
    "principal_axis",
    "stop_distances",
    "stop_order",
    "stop_path_length",
]

logger = logging.getLogger(__name__)

Metric = Literal["euclidean", "manhattan", "chebyshev"]
_METRICS = ("euclidean", "manhattan", "chebyshev")

#: Table 2 of the paper: the six platform stop centres C1..C6, (x, y) [mm].
TABLE2_CENTRES_XY = np.array(
    [[469.0, 2685.0], [465.0, 1611.0], [461.0, 537.0], [1451.0, 552.0], [1447.0, 1622.0],
     [1443.0, 2691.0]]
)  # fmt: skip
#: The paper's reported platform order C1 C2 C3 C6 C5 C4 (0-based indices into Table 2).
PAPER_STOP_SEQUENCE = (0, 1, 2, 5, 4, 3)

#: callback ``(points (N, 3), stop_xyz (3,)) -> (N,) bool``
ZoneTest = Callable[[np.ndarray, np.ndarray], np.ndarray]


def _as_xy(points_xy: np.ndarray, name: str = "points_xy", min_points: int = 1) -> np.ndarray:
    p = np.asarray(points_xy, dtype=float)
    if p.ndim != 2 or p.shape[1] < 2:
        raise InputError(f"{name} must have shape (N, 2), got {p.shape}")
    p = p[:, :2]
    if len(p) < min_points:
        raise InputError(f"{name} needs at least {min_points} points, got {len(p)}")
    if not np.all(np.isfinite(p)):
        raise InputError(f"{name} must be finite")
    return p


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


class PrincipalAxis(NamedTuple):
    """The principal direction of a planar point set (Eqs. 28-29).

    Attributes:
        angle: direction of the major axis from +x, in (−π/2, π/2] [rad].
        centre: the centroid (x̄, ȳ) [mm].
    """

    angle: float
    centre: np.ndarray


class Rectangle(NamedTuple):
    """An oriented rectangle in the xy plane.

    Attributes:
        centre: (2,) centre [mm].
        angle: direction of the length axis ``u`` from +x [rad].
        length: extent along ``u`` [mm] (the longer side).
        width: extent along ``v`` [mm].
        corners: (4, 2) corners [mm], counter-clockwise from (−u, −v).
    """

    centre: np.ndarray
    angle: float
    length: float
    width: float
    corners: np.ndarray

    def to_local(self, points_xy: np.ndarray) -> np.ndarray:
        """World xy (N, 2) [mm] → rectangle frame (u, v) (N, 2) [mm]."""
        return (np.asarray(points_xy, dtype=float)[:, :2] - self.centre) @ _rotation(self.angle)

    def to_world(self, uv: np.ndarray) -> np.ndarray:
        """Rectangle frame (u, v) (N, 2) [mm] → world xy (N, 2) [mm]."""
        return np.asarray(uv, dtype=float) @ _rotation(self.angle).T + self.centre

    @property
    def area(self) -> float:
        """Area [mm²]."""
        return self.length * self.width


def principal_axis(points_xy: np.ndarray) -> PrincipalAxis:
    """Principal direction of planar points from their central moments.

    Eq. 28: ``θ = atan2(2 M11, M20 − M02) / 2`` with Eq. 29's central moments
    ``M_pq = Σ (x − x̄)^p (y − ȳ)^q``; the same direction as the PCA major axis.

    Args:
        points_xy: (N, 2) points [mm]; extra columns (z) are ignored.

    Returns:
        The major-axis angle [rad] and the centroid [mm].
    """
    p = _as_xy(points_xy)
    centre = p.mean(axis=0)
    d = p - centre
    m11 = float(np.sum(d[:, 0] * d[:, 1]))  # Eq. 29
    m20 = float(np.sum(d[:, 0] ** 2))
    m02 = float(np.sum(d[:, 1] ** 2))
    angle = 0.5 * math.atan2(2.0 * m11, m20 - m02)  # Eq. 28
    return PrincipalAxis(angle=_wrap_half_pi(angle), centre=centre)


def _wrap_half_pi(angle: float) -> float:
    """Wraps an axis direction (defined modulo π) into (−π/2, π/2]."""
    a = (angle + math.pi / 2.0) % math.pi - math.pi / 2.0
    return math.pi / 2.0 if math.isclose(a, -math.pi / 2.0) else a


def _rectangle_along(p: np.ndarray, angle: float) -> Rectangle:
    uv = p @ _rotation(angle)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    length, width = hi - lo
    if width > length:  # keep u along the longer side
        angle = _wrap_half_pi(angle + math.pi / 2.0)
        return _rectangle_along(p, angle)
    centre_uv = 0.5 * (lo + hi)
    centre = _rotation(angle) @ centre_uv
    rect = Rectangle(centre, angle, float(length), float(width), np.zeros((4, 2)))
    half = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * 0.5 * np.array([length, width])
    return rect._replace(corners=rect.to_world(half))


def envelope_rectangle(
    points_xy: np.ndarray, method: Literal["principal", "min_area"] = "principal"
) -> Rectangle:
    """The envelope rectangle of planar points.

    Args:
        points_xy: (N, 2) points [mm]; extra columns (z) are ignored.
        method: ``"principal"`` (the paper's Fig. 15): the bounding rectangle aligned
            with the principal axis (Eq. 28); ``"min_area"``: the true minimum-area
            enclosing rectangle (rotating calipers, shapely's
            ``minimum_rotated_rectangle``). They agree for rectangular point sets.

    Returns:
        The rectangle, its ``u`` axis along the longer side.
    """
    p = _as_xy(points_xy)
    if method == "principal":
        return _rectangle_along(p, principal_axis(p).angle)
    if method == "min_area":
        import shapely

        hull = shapely.MultiPoint(p).minimum_rotated_rectangle
        if hull.geom_type != "Polygon":  # collinear points: fall back to the principal axis
            return _rectangle_along(p, principal_axis(p).angle)
        c = np.asarray(hull.exterior.coords)[:4]
        e = c[1] - c[0]
        return _rectangle_along(p, _wrap_half_pi(math.atan2(e[1], e[0])))
    raise InputError(f"unknown envelope method {method!r}; choose 'principal' or 'min_area'")


def circles_per_axis(extent: float, radius: float) -> int:
    """Eq. 30, first line: ``n = floor(l_max / (√2 r)) + 1`` circles along one axis.

    Args:
        extent: the rectangle's side ``l_max`` [mm].
        radius: the workspace cylinder radius ``r`` [mm].
    """
    if not radius > 0.0:
        raise InputError(f"radius must be positive, got {radius}")
    if not extent >= 0.0:
        raise InputError(f"extent must be non-negative, got {extent}")
    return math.floor(extent / (math.sqrt(2.0) * radius)) + 1


class CircleCover(NamedTuple):
    """A grid of circles covering a rectangle (Fig. 16, Eq. 30).

    Attributes:
        n_long: circles along the rectangle's length ``u``.
        n_short: circles along its width ``v``.
        l: (n_long,) cell lengths along ``u`` [mm].
        h: (n_short,) cell sizes along ``v`` [mm] (the paper's h_1, h_2, ...).
        offset: (P_u, P_v) [mm], how far the filled area starts before the rectangle's
            edge along ``u`` and ``v`` (the paper's P_y and P_x for the roof).
        centres_uv: (n_long·n_short, 2) circle centres in the rectangle frame [mm].
        centres_xy: the same in world xy [mm], numbered column by column across ``v``,
            alternating direction along ``u`` (as C1..C6 in Table 2).
    """

    n_long: int
    n_short: int
    l: np.ndarray
    h: np.ndarray
    offset: np.ndarray
    centres_uv: np.ndarray
    centres_xy: np.ndarray


def _cell_length(h: np.ndarray, radius: float) -> float:
    """Largest cell length a circle of ``radius`` allows next to cells ``h`` (Eq. 30)."""
    return math.sqrt(max(4.0 * radius**2 - float(np.max(h)) ** 2, 0.0))


def _cover_from(
    rect: Rectangle, radius: float, h: np.ndarray, offset: np.ndarray, n_long: int
) -> CircleCover:
    l_cell = _cell_length(h, radius)
    l = np.full(n_long, l_cell)
    u = -0.5 * rect.length - offset[0] + np.cumsum(l) - 0.5 * l
    v = -0.5 * rect.width - offset[1] + np.cumsum(h) - 0.5 * h
    rows = []
    for j, vj in enumerate(v):
        us = u[::-1] if j % 2 == 0 else u  # serpentine numbering as in Table 2
        rows.append(np.column_stack([us, np.full(n_long, vj)]))
    uv = np.vstack(rows)
    return CircleCover(n_long, len(h), l, h, offset, uv, rect.to_world(uv))


def _slack(rect: Rectangle, radius: float, h: np.ndarray, n_long: int) -> tuple[float, float]:
    """(slack_u, slack_v) [mm]: how much longer the filled area is than the rectangle."""
    return n_long * _cell_length(h, radius) - rect.length, float(np.sum(h)) - rect.width


def circle_cover(
    rect: Rectangle,
    radius: float,
    *,
    h: np.ndarray | None = None,
    offset: tuple[float, float] | None = None,
) -> CircleCover:
    """Circles covering ``rect`` with the counts of Eq. 30.

    Args:
        rect: the target rectangle.
        radius: workspace cylinder radius ``r`` [mm] (727.6 mm for the UR5, Eq. 13).
        h: cell sizes across the width [mm], one per circle along ``v``; default the
            equal split ``width / n_short``.
        offset: (P_u, P_v) [mm], each in ``[0, slack]``; default centred.

    Returns:
        The cover. Raises :class:`InputError` when ``h`` or ``offset`` violate Eq. 30.
    """
    n_long = circles_per_axis(rect.length, radius)
    n_short = circles_per_axis(rect.width, radius)
    h_arr = np.full(n_short, rect.width / n_short) if h is None else np.asarray(h, dtype=float)
    if h_arr.shape != (n_short,):
        raise InputError(f"h must hold {n_short} cell sizes (Eq. 30), got shape {h_arr.shape}")
    if np.any(h_arr <= 0.0) or np.max(h_arr) >= 2.0 * radius:
        raise InputError(f"cell sizes h must lie in (0, 2r) = (0, {2 * radius:g}) mm")
    slack_u, slack_v = _slack(rect, radius, h_arr, n_long)
    tol = 1e-9 * max(rect.length, 1.0)
    if slack_u < -tol or slack_v < -tol:
        raise InputError(
            f"cells h = {h_arr.tolist()} mm do not cover the {rect.length:g} × {rect.width:g} "
            "mm rectangle (Eq. 30)"
        )
    off = (
        np.array([max(slack_u, 0.0), max(slack_v, 0.0)]) / 2.0
        if offset is None
        else np.asarray(offset, dtype=float)
    )
    if off.shape != (2,) or np.any(off < -tol) or off[0] > slack_u + tol or off[1] > slack_v + tol:
        raise InputError(
            f"offset must lie in [0, {slack_u:g}] × [0, {slack_v:g}] mm, got {off.tolist()}"
        )
    return _cover_from(rect, radius, h_arr, off, n_long)


class Partition(NamedTuple):
    """Platform stops and the zone each target point is painted from.

    Attributes:
        stops: (K, 3) platform stop positions, world frame [mm].
        zone_of_point: (N,) index into ``stops`` of each point's zone.
        n_nonrecommended: points that no stop has in its recommended zone.
        recommended: (N,) whether each point is recommended from its own stop.
        cover: the chosen circle cover (h, offsets); its centres include dropped stops.
        rectangle: the envelope rectangle.
        n_candidates: how many (h, offset) combinations the search evaluated.
    """

    stops: np.ndarray
    zone_of_point: np.ndarray
    n_nonrecommended: int
    recommended: np.ndarray
    cover: CircleCover
    rectangle: Rectangle
    n_candidates: int


def _grid(centre: float, lo: float, hi: float, step: float) -> np.ndarray:
    """Values ``centre + k·step`` inside [lo, hi] (``centre`` clipped into the range)."""
    if hi < lo:
        return np.empty(0)
    c = min(max(centre, lo), hi)
    k_lo = math.ceil((lo - c) / step - 1e-9)
    k_hi = math.floor((hi - c) / step + 1e-9)
    return c + step * np.arange(k_lo, k_hi + 1)


def _cylinder_reach(radius: float) -> ZoneTest:
    def in_reach(points: np.ndarray, stop_xyz: np.ndarray) -> np.ndarray:
        return np.hypot(points[:, 0] - stop_xyz[0], points[:, 1] - stop_xyz[1]) <= radius

    return in_reach


def assign_zones(
    points: np.ndarray, recommended: np.ndarray, reachable: np.ndarray, stops_xy: np.ndarray
) -> np.ndarray:
    """The paper's greedy assignment of points to platform stops (Sec. 5.2).

    Repeatedly the stop that has the most unassigned points in its recommended zone takes
    them all; points recommended from no stop go to the nearest (xy) stop that reaches
    them.

    Args:
        points: (N, 2|3) target points [mm].
        recommended: (K, N) bool, point recommended from stop k.
        reachable: (K, N) bool, point reachable from stop k.
        stops_xy: (K, 2) stop positions [mm].

    Returns:
        (N,) zone index per point; −1 where no stop reaches the point.
    """
    n = recommended.shape[1]
    zone = np.full(n, -1, dtype=np.intp)
    free = np.ones(n, dtype=bool)
    while True:
        gain = (recommended & free).sum(axis=1)
        k = int(np.argmax(gain))
        if gain[k] == 0:
            break
        take = recommended[k] & free
        zone[take] = k
        free &= ~take
    if free.any():
        d = np.hypot(
            points[free, 0][None, :] - stops_xy[:, 0:1], points[free, 1][None, :] - stops_xy[:, 1:2]
        )
        d = np.where(reachable[:, free], d, np.inf)
        best = np.argmin(d, axis=0)
        ok = np.isfinite(d[best, np.arange(d.shape[1])])
        zone[np.flatnonzero(free)[ok]] = best[ok]
    return zone


def partition(
    points: np.ndarray,
    radius: float,
    in_recommended: ZoneTest,
    *,
    in_reach: ZoneTest | None = None,
    stop_z: float | None = None,
    rectangle: Rectangle | None = None,
    envelope: Literal["principal", "min_area"] = "principal",
    step: float = 20.0,
    max_candidates: int = 200_000,
) -> Partition:
    """Exhaustive search of the circle cover minimising non-recommended points (Sec. 5.1.2).

    For every cell-size vector ``h`` (one entry per circle across the rectangle's width)
    and every offset (P_u, P_v) on a grid of step ``step`` that satisfy Eq. 30, the stops
    are the circle centres; the objective is the number of points that no stop has in its
    recommended zone (Fig. 28). The best cover's points are then assigned greedily
    (:func:`assign_zones`).

    Args:
        points: (N, 3) target points, world frame [mm] (e.g. the arm-flange points of
            Eq. 27).
        radius: workspace cylinder radius [mm] (727.6 mm for the UR5, Eq. 13).
        in_recommended: ``(points (N, 3), stop_xyz (3,)) -> (N,) bool``, the points the
            arm paints from its recommended zone with the platform at ``stop_xyz``.
        in_reach: the same for "reachable at all"; default: xy distance ≤ ``radius``.
        stop_z: platform height of all stops [mm]; default the highest point's z (the
            caller should pass the height its workspace model wants).
        rectangle: the envelope rectangle; default :func:`envelope_rectangle`.
        envelope: the envelope method when ``rectangle`` is not given.
        step: grid step of ``h`` and the offsets [mm] (the paper's 1 mm is slow).
        max_candidates: refuse searches larger than this (:class:`InputError`).

    Returns:
        The partition. Raises :class:`InfeasibleError` (``reason="reach"``) when every
        candidate leaves a point that no stop can reach.
    """
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise InputError(f"points must have shape (N, 3) with N ≥ 1, got {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise InputError("points must be finite")
    if not radius > 0.0:
        raise InputError(f"radius must be positive, got {radius}")
    if not step > 0.0:
        raise InputError(f"step must be positive, got {step}")
    rect = envelope_rectangle(pts, envelope) if rectangle is None else rectangle
    reach = _cylinder_reach(radius) if in_reach is None else in_reach
    z = float(pts[:, 2].max()) if stop_z is None else float(stop_z)
    n_long = circles_per_axis(rect.length, radius)
    n_short = circles_per_axis(rect.width, radius)

    # cell sizes across the width: each h_j ≤ h_cap so that n_long cells of length
    # sqrt(4r² − h²) still span the length; together they must span the width (Eq. 30)
    h_cap = min(math.sqrt(max(4.0 * radius**2 - (rect.length / n_long) ** 2, 0.0)), 2 * radius)
    h_lo = max(rect.width - (n_short - 1) * h_cap, step / 2.0)
    h_vals = _grid(rect.width / n_short, h_lo, h_cap, step)
    h_sets = [
        np.array(hs)
        for hs in itertools.product(h_vals, repeat=n_short)
        if sum(hs) >= rect.width - 1e-9
    ]
    if not h_sets:  # step coarser than the feasible band: take the equal split
        h_sets = [np.full(n_short, rect.width / n_short)]
    candidates: list[tuple[np.ndarray, np.ndarray, float]] = []
    for h in h_sets:
        slack_u, slack_v = _slack(rect, radius, h, n_long)
        if slack_u < -1e-9:
            continue
        pu = _grid(slack_u / 2.0, 0.0, max(slack_u, 0.0), step)
        pv = _grid(slack_v / 2.0, 0.0, max(slack_v, 0.0), step)
        for a in pu:
            for b in pv:
                dev = abs(a - slack_u / 2) + abs(b - slack_v / 2) + float(np.ptp(h))
                candidates.append((h, np.array([a, b]), dev))
        if len(candidates) > max_candidates:
            raise InputError(
                f"partition search has over {max_candidates} candidates; increase step "
                f"(now {step:g} mm)"
            )

    # every candidate's stops, the distinct stops among them, one callback per distinct stop
    covers = [_cover_from(rect, radius, h, off, n_long) for h, off, _ in candidates]
    centres_all = np.stack([c.centres_xy for c in covers])  # (C, K, 2)
    uniq, inverse = np.unique(np.round(centres_all.reshape(-1, 2), 6), axis=0, return_inverse=True)
    inverse = inverse.reshape(centres_all.shape[:2])
    rec_u = np.empty((len(uniq), len(pts)), dtype=bool)
    rch_u = np.empty((len(uniq), len(pts)), dtype=bool)
    for i, c in enumerate(uniq):
        s = np.array([c[0], c[1], z])
        rec = np.asarray(in_recommended(pts, s), dtype=bool)
        rch = np.asarray(reach(pts, s), dtype=bool)
        if rec.shape != (len(pts),) or rch.shape != (len(pts),):
            raise ValueError("zone callbacks must return one bool per point")
        rec_u[i], rch_u[i] = rec, rch | rec
    # objective (Fig. 28) for all candidates: union of the stops' zones on packed bits
    rec_bits, rch_bits = np.packbits(rec_u, axis=1), np.packbits(rch_u, axis=1)
    popcount = np.array([bin(b).count("1") for b in range(256)], dtype=np.int64)
    n_rec = np.empty(len(candidates), dtype=np.int64)
    all_reached = np.empty(len(candidates), dtype=bool)
    full = int(np.packbits(np.ones(len(pts), dtype=bool)).astype(np.int64).sum())
    for lo in range(0, len(candidates), 2048):
        idx = inverse[lo : lo + 2048]
        u_rec = np.bitwise_or.reduce(rec_bits[idx], axis=1)
        u_rch = np.bitwise_or.reduce(rch_bits[idx], axis=1)
        n_rec[lo : lo + 2048] = popcount[u_rec].sum(axis=1)
        all_reached[lo : lo + 2048] = u_rch.astype(np.int64).sum(axis=1) == full
    if not all_reached.any():
        raise InfeasibleError(
            "a region no platform position can reach: every circle cover leaves target "
            "points outside all stops' reach",
            reason="reach",
        )
    dev = np.array([d for _, _, d in candidates])
    ok = np.flatnonzero(all_reached)
    n_bad = len(pts) - n_rec[ok]
    i_best = int(ok[np.lexsort((dev[ok], n_bad))[0]])
    best_cover = covers[i_best]
    n_nonrec = int(len(pts) - n_rec[i_best])

    centres = best_cover.centres_xy
    rec_k, rch_k = rec_u[inverse[i_best]], rch_u[inverse[i_best]]
    zone = assign_zones(pts, rec_k, rch_k, centres)
    used = np.unique(zone)
    remap = np.full(len(centres), -1, dtype=np.intp)
    remap[used] = np.arange(len(used))
    stops = np.column_stack([centres[used], np.full(len(used), z)])
    recommended = rec_k[zone, np.arange(len(pts))]
    logger.debug(
        "partition: %d candidates, %d stops, %d non-recommended points",
        len(candidates),
        len(used),
        n_nonrec,
    )
    return Partition(
        stops=stops,
        zone_of_point=remap[zone],
        n_nonrecommended=n_nonrec,
        recommended=recommended,
        cover=best_cover,
        rectangle=rect,
        n_candidates=len(candidates),
    )


def _check_metric(metric: str) -> None:
    if metric not in _METRICS:
        raise InputError(f"unknown metric {metric!r}; choose one of {', '.join(_METRICS)}")


def stop_distances(a: np.ndarray, b: np.ndarray, metric: Metric = "euclidean") -> np.ndarray:
    """Pairwise platform travel distances [mm] between xy points (broadcasting on ``...``).

    Args:
        a: (..., 2) points [mm].
        b: (..., 2) points [mm].
        metric: ``"euclidean"`` (straight line), ``"manhattan"`` (|Δx| + |Δy|, the axes
            moved one after another) or ``"chebyshev"`` (max(|Δx|, |Δy|), both axes moved
            at once at equal speed: proportional to travel time).
    """
    _check_metric(metric)
    d = np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))
    if metric == "euclidean":
        return np.hypot(d[..., 0], d[..., 1])
    if metric == "manhattan":
        return d[..., 0] + d[..., 1]
    return np.max(d, axis=-1)


class Order(NamedTuple):
    """A platform visiting order.

    Attributes:
        order: (K,) indices into the stops, in visiting order.
        length: travel from ``start`` through all stops (and back if closed) [mm].
    """

    order: np.ndarray
    length: float


def stop_path_length(
    stops_xy: np.ndarray,
    order: np.ndarray,
    start: tuple[float, float] = (0.0, 0.0),
    metric: Metric = "euclidean",
    closed: bool = False,
) -> float:
    """Platform travel [mm] from ``start`` through ``stops_xy[order]`` (back if ``closed``)."""
    p = _as_xy(stops_xy, "stops_xy")
    s = np.asarray(start, dtype=float).reshape(1, 2)
    seq = np.vstack([s, p[np.asarray(order)]] + ([s] if closed else []))
    return float(stop_distances(seq[:-1], seq[1:], metric).sum())


def stop_order(
    stops_xy: np.ndarray,
    start: tuple[float, float] = (0.0, 0.0),
    metric: Metric = "euclidean",
    closed: bool = False,
) -> Order:
    """Shortest platform order by exact enumeration of all K! orders (Sec. 5.1.3).

    Args:
        stops_xy: (K, 2) stop positions [mm], K ≤ 9 (extra columns are ignored).
        start: the platform's start (the paper: its zero) [mm].
        metric: travel distance, see :func:`stop_distances`.
        closed: return to ``start`` at the end (the paper's model) or not (default).

    Returns:
        The optimal order (ties: the lexicographically first) and its length [mm].
    """
    p = _as_xy(stops_xy, "stops_xy")
    _check_metric(metric)
    k = len(p)
    if k > 9:
        raise InputError(f"exact stop ordering supports at most 9 stops, got {k}")
    nodes = np.vstack([p, np.asarray(start, dtype=float).reshape(1, 2)])  # start = node k
    dist = stop_distances(nodes[:, None, :], nodes[None, :, :], metric)
    perms = np.array(list(itertools.permutations(range(k))), dtype=np.intp).reshape(-1, k)
    total = dist[k, perms[:, 0]] + dist[perms[:, :-1], perms[:, 1:]].sum(axis=1)
    if closed:
        total = total + dist[perms[:, -1], k]
    i = int(np.argmin(total))
    return Order(order=perms[i].copy(), length=float(total[i]))
