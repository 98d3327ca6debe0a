"""Path metrics of paper 02 (Engemann et al., Sec. 3.1): aMSE (Eq. 5) and path length.

Eq. 5 averages, over the n positions a_i of a planned path A, the squared distance d_i to
the closest position of the reference path B. The paper's B is a hand-annotated list of
positions; ours (:mod:`airis.inspection.reference`) is a polyline, so d_i is the exact
distance from a_i to the polyline (the limit of ever denser sampling of B). ERRATA 02: the
paper reports aMSE in [m] although it is a squared quantity; we report m².

Example:
    >>> amse([[0.0, 1.0], [2.0, -1.0]], [[0.0, 0.0], [4.0, 0.0]])
    1.0
    >>> path_length([[0, 0], [3, 0], [3, 4]])
    7.0
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["amse", "distance_to_polyline", "path_length"]

#: positions × segments evaluated at once (bounds the temporary arrays)
_CHUNK = 1 << 21


def _points(name: str, xy: ArrayLike, min_count: int = 1) -> np.ndarray:
    a = np.asarray(xy, dtype=float)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < min_count:
        raise ValueError(f"{name} must be an (N, 2) array with N >= {min_count}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def distance_to_polyline(points_xy: ArrayLike, polyline_xy: ArrayLike) -> np.ndarray:
    """Exact Euclidean distance from each point to a polyline.

    Args:
        points_xy: (N, 2) positions [m].
        polyline_xy: (M, 2) vertices [m], M >= 1 (one vertex: the distance to that point).

    Returns:
        (N,) distances [m].
    """
    return _distances(_points("points_xy", points_xy), _points("polyline_xy", polyline_xy))


def _distances(p: np.ndarray, b: np.ndarray) -> np.ndarray:
    if len(b) == 1:
        return np.linalg.norm(p - b[0], axis=1)
    a0, seg = b[:-1], np.diff(b, axis=0)  # (S, 2)
    seg_len2 = np.einsum("ij,ij->i", seg, seg)
    safe = np.where(seg_len2 > 0, seg_len2, 1.0)
    out = np.empty(len(p))
    step = max(1, _CHUNK // len(seg))
    for i in range(0, len(p), step):
        q = p[i : i + step, None, :] - a0[None]  # (n, S, 2)
        t = np.clip(np.einsum("nsk,sk->ns", q, seg) / safe, 0.0, 1.0)
        r = q - t[..., None] * seg[None]
        out[i : i + step] = np.sqrt(np.einsum("nsk,nsk->ns", r, r).min(axis=1))
    return out


def amse(path_xy: ArrayLike, reference_xy: ArrayLike) -> float:
    """Eq. 5: the mean over the path's positions of the squared distance to the reference.

    Args:
        path_xy: (n, 2) planned positions a_i [m] (cell centres, start to goal).
        reference_xy: (M, 2) reference polyline B [m].

    Returns:
        aMSE [m²].
    """
    d = _distances(_points("path_xy", path_xy), _points("reference_xy", reference_xy))
    return float(np.mean(d * d))  # Eq. 5


def path_length(path_xy: ArrayLike) -> float:
    """Length of a polyline [m] (0 for a single position)."""
    p = _points("path_xy", path_xy)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())
