"""Spray spacing and target compression for paper 04 (Wang et al., Appl. Sci. 12, 7219).

Eq. 6 relates the coverage p (the overlap of two neighbouring spray circles of radius r
whose centres are d apart, as a fraction of one circle) to d; :func:`spacing` solves it
for d. ERRATA 04: the exact lens area gives
p = [4r² arccos(d/2r) − 2d √(r² − d²/4)] / (2π r²) ("exact", the default); the paper
prints d instead of 2d in the numerator ("printed"). For r = 50 mm and p = 0.4 (Sec. 2.5,
6.1): exact d = 49.2 mm, printed d = 64.1 mm.

Eq. 7 compresses the targets by snapping them to a cubic lattice of pitch
k = floor(d/√3) [mm] (the paper's floor makes k a whole number of millimetres):
P = round(P/k)·k. A cell of pitch k has the space diagonal k√3 ≤ d, so two targets
merged into one never lie further apart than the spray spacing d. All targets that
snap to the same lattice point become one compressed target (:func:`compress`).

Representative (the paper keeps the lattice point itself, which lies up to k√3/2 off
the surface, far beyond its 5 mm position tolerance; our default is a member):
``"member"`` (default) keeps the member closest to the members' mean, so it lies on
the surface and within k√3 ≤ d of every member; ``"lattice"`` keeps the paper's
lattice point, within k√3/2 ≤ d/2 of every member. The normal is the normalized mean
of the members' normals (the representative's own normal if that mean vanishes). The
paper does not re-project points onto the surface, and neither do we.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.optimize import brentq

from airis.errors import InputError


def overlap_ratio(d: float, radius: float, formula: Literal["exact", "printed"] = "exact") -> float:
    """Coverage p of two circles of radius ``radius`` whose centres are ``d`` apart (Eq. 6).

    Args:
        d: centre distance [mm], 0 ≤ d ≤ 2·radius.
        radius: spray circle radius r [mm].
        formula: ``"exact"`` (ERRATA 04) or ``"printed"`` (the paper's Eq. 6).

    Returns:
        The overlap area over the circle area (exact), or the printed expression.
    """
    r = float(radius)
    q = min(max(d / (2.0 * r), 0.0), 1.0)
    root = math.sqrt(max(r * r - d * d / 4.0, 0.0))
    lens = 2.0 * d * root if formula == "exact" else d * root  # ERRATA 04: 2d, printed d
    return (4.0 * r * r * math.acos(q) - lens) / (2.0 * math.pi * r * r)


def spacing(
    radius: float, coverage: float, formula: Literal["exact", "printed"] = "exact"
) -> float:
    """Target spacing d for spray radius r and coverage p (Eq. 6 solved for d).

    Args:
        radius: spray circle radius r at the stand-off [mm].
        coverage: p in (0, 1); the paper uses 0.4.
        formula: ``"exact"`` (default, ERRATA 04) or ``"printed"``.

    Returns:
        d [mm] (r = 50, p = 0.4: 49.2 exact, 64.1 printed).

    Raises:
        InputError: r not positive, p outside (0, 1), or an unknown formula.
    """
    if formula not in ("exact", "printed"):
        raise InputError(f"unknown coverage formula {formula!r}; choose 'exact' or 'printed'")
    if not (math.isfinite(radius) and radius > 0.0):
        raise InputError(f"spray radius must be a positive length in mm, got {radius!r}")
    if not (0.0 < coverage < 1.0):
        raise InputError(f"coverage must lie strictly between 0 and 1, got {coverage!r}")
    # both expressions fall monotonically from 1 (d = 0) to 0 (d = 2r)
    return float(
        brentq(
            lambda d: overlap_ratio(d, radius, formula) - coverage,
            0.0,
            2.0 * radius,
            xtol=1e-12,
        )
    )


def lattice_pitch(d: float) -> int:
    """The compression lattice pitch k = floor(d/√3) [mm] of Eq. 7.

    Raises:
        InputError: d < √3 mm (k would be 0).
    """
    k = math.floor(d / math.sqrt(3.0))  # Eq. 7
    if k < 1:
        raise InputError(f"spacing d = {d!r} mm is below √3 mm; Eq. 7 needs k = floor(d/√3) ≥ 1")
    return k


def default_h_min(d: float) -> float:
    """Our default filling altitude h_min = k/2 for spray spacing ``d`` [mm].

    The paper gives h_min only for its demonstration triangle (0.05, Sec. 2.2). Half the
    Eq. 7 lattice pitch makes linear filling place points at most k/2 apart, so every
    lattice cell the surface crosses receives targets (on the car roof, r = 50 mm,
    p = 0.4: k = 28 mm, h_min = 14 mm).
    """
    return lattice_pitch(d) / 2.0


@dataclass(frozen=True, eq=False)
class Compressed:
    """Compressed targets.

    Attributes:
        points: (C, 3) representative positions [mm].
        normals: (C, 3) unit normals.
        label: (N,) index of the compressed target each original point maps to.
        members: C arrays; ``members[c]`` holds the (sorted) original indices of target c.
        pitch: the lattice pitch k [mm].
    """

    points: np.ndarray
    normals: np.ndarray
    label: np.ndarray
    members: tuple[np.ndarray, ...]
    pitch: int


def compress(
    points: np.ndarray,
    normals: np.ndarray,
    d: float,
    *,
    representative: Literal["member", "lattice"] = "member",
) -> Compressed:
    """Merge targets that snap to the same Eq. 7 lattice point.

    Args:
        points: (N, 3) target points [mm].
        normals: (N, 3) unit normals.
        d: spray spacing [mm] (:func:`spacing`).
        representative: ``"member"`` (member closest to the mean; on the surface) or
            ``"lattice"`` (the paper's snapped point).

    Returns:
        The compressed targets, ordered by lattice index (x, then y, then z).

    Raises:
        InputError: empty or mismatched input, d < √3 mm, or an unknown representative.
    """
    if representative not in ("member", "lattice"):
        raise InputError(f"unknown representative {representative!r}; choose 'member' or 'lattice'")
    p = np.asarray(points, float).reshape(-1, 3)
    n = np.asarray(normals, float).reshape(-1, 3)
    if len(p) == 0 or p.shape != n.shape:
        raise InputError(f"need matching non-empty points and normals, got {p.shape}, {n.shape}")
    k = lattice_pitch(d)
    cell = np.round(p / k).astype(np.int64)  # Eq. 7: P = round(P/k)·k
    keys, label = np.unique(cell, axis=0, return_inverse=True)
    label = label.ravel()
    c = len(keys)
    count = np.bincount(label, minlength=c).astype(float)
    mean = np.stack([np.bincount(label, p[:, i], c) for i in range(3)], 1) / count[:, None]
    nsum = np.stack([np.bincount(label, n[:, i], c) for i in range(3)], 1)
    order = np.argsort(label, kind="stable")
    bounds = np.cumsum(np.bincount(label, minlength=c))[:-1]
    members = tuple(np.split(order, bounds))
    # member closest to its cell's mean
    dist = np.linalg.norm(p - mean[label], axis=1)
    sort2 = np.lexsort((dist, label))  # by label, then distance
    first = np.r_[0, bounds]
    rep = sort2[first]
    if representative == "member":
        rep_pts = p[rep]
    else:
        rep_pts = keys.astype(float) * k
    nn = np.linalg.norm(nsum, axis=1)
    own = n[rep] / np.linalg.norm(n[rep], axis=1, keepdims=True)
    ok = nn > 1e-9 * count
    rep_n = np.where(ok[:, None], nsum / np.where(ok, nn, 1.0)[:, None], own)
    return Compressed(rep_pts, rep_n, label, members, k)
