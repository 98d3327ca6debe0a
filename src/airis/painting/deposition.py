"""Paint film thickness from a spray program (beyond paper 04, Wang et al. 2022).

The paper sizes the target spacing by the overlap of 50 mm spray circles (Eq. 6) but
reports no coating thickness (ERRATA 04). This module predicts one with a standard
point-source cone model, so that spacings and programs can be compared.

Model. Target j (surface point p_j, outward normal n_j) puts the gun at
g_j = p_j + standoff·n_j, spraying along a_j = −n_j, for ``dwell_j`` seconds at a film
deposition rate Q (``rate``, deposited film volume per second [mm³/s]). The paint
leaves g_j in straight rays; on the reference plane normal to a_j at ``reference_distance``
h from the gun it lays the film-rate profile Q·F(ρ') with ∫F dA = 1:

* ``"gaussian"``: F = exp(−ρ'²/2σ²)/(2πσ²), σ = r/2 (86.5 % of the paint inside r);
* ``"beta"``: F = β/(πr²)·(1 − ρ'²/r²)^(β−1) for ρ' < r, 0 outside (β = 2: parabolic).

A surface sample x with outward normal m on the ray at angle ψ from the axis, distance
l from the gun and incidence angle γ (cos γ = −u·m for the ray direction u) gets, by
conservation of paint in the ray tube,

    T(x) = Σ_j dwell_j·Q·F(ρ'_j)·cos γ_j·h² / (l_j² cos³ψ_j),   ρ'_j = h·tan ψ_j,

which is F on the reference plane itself, falls with the stand-off as (h/l)² and with
the incidence as cos γ, and integrates over any plane that catches the whole cone to
dwell·Q. Back-facing samples (cos γ ≤ 0) and samples behind the gun get nothing.
Contributions are summed over the targets within ``cutoff``·r (times
standoff/reference_distance if larger than 1) of the sample (cKDTree), in chunks.

Units: lengths mm, dwell s, rate mm³/s; thickness in µm (1 mm³/s for 1 s spread over
1 mm² is 1000 µm; with the defaults the values are relative).
"""

from __future__ import annotations

import math
from typing import Literal, NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from airis.errors import InputError

STANDOFF = 113.0  #: gun-to-target distance, the paper's T_dis = Trans(0, 0, 113) [mm]


class Thickness(NamedTuple):
    """Film thickness at the surface samples.

    Attributes:
        values: (M,) thickness [µm].
        mean: mean thickness [µm].
        min: smallest thickness [µm].
        max: largest thickness [µm].
        cv: coefficient of variation std/mean (NaN if the mean is 0).
    """

    values: np.ndarray
    mean: float
    min: float
    max: float
    cv: float


def dwell_from_speed(spacing: float, speed: float) -> float:
    """Dwell per target [s] that stands for a continuous pass at tool speed ``speed``.

    Args:
        spacing: distance between consecutive targets along the pass [mm].
        speed: tool speed [mm/s].
    """
    if not (speed > 0.0 and spacing > 0.0):
        raise InputError(f"spacing and speed must be positive, got {spacing!r}, {speed!r}")
    return spacing / speed


def _profile(rho: np.ndarray, radius: float, model: str, beta: float) -> np.ndarray:
    """Normalized film-rate profile F(ρ') on the reference plane [1/mm²]."""
    if model == "gaussian":
        sigma = radius / 2.0
        return np.exp(-0.5 * (rho / sigma) ** 2) / (2.0 * math.pi * sigma**2)
    q = np.clip(1.0 - (rho / radius) ** 2, 0.0, None)
    return beta / (math.pi * radius**2) * q ** (beta - 1.0)


def thickness_map(
    targets: np.ndarray,
    target_normals: np.ndarray,
    sample_points: np.ndarray,
    sample_normals: np.ndarray,
    radius: float,
    *,
    model: Literal["gaussian", "beta"] = "gaussian",
    standoff: float = STANDOFF,
    reference_distance: float = STANDOFF,
    dwell: float | np.ndarray = 1.0,
    rate: float = 1.0,
    beta: float = 2.0,
    cutoff: float = 2.0,
    chunk: int = 20_000,
) -> Thickness:
    """Film thickness at surface samples from an ordered program of spray targets.

    Args:
        targets: (N, 3) target points on the surface [mm].
        target_normals: (N, 3) outward normals at the targets (the spray is along −n).
        sample_points: (M, 3) surface samples [mm].
        sample_normals: (M, 3) outward normals at the samples.
        radius: spray circle radius r at ``reference_distance`` [mm] (the paper: 50).
        model: ``"gaussian"`` or ``"beta"`` footprint.
        standoff: gun distance from each target along its normal [mm].
        reference_distance: distance at which the footprint has radius r [mm].
        dwell: time per target [s], scalar or (N,).
        rate: deposited film volume per second [mm³/s].
        beta: exponent of the beta footprint (> 1).
        cutoff: search radius around each sample in units of r.
        chunk: samples per vectorized block.

    Returns:
        The thickness map and its statistics [µm].

    Raises:
        InputError: bad shapes or parameter values.
    """
    tp = np.asarray(targets, float).reshape(-1, 3)
    tn = np.asarray(target_normals, float).reshape(-1, 3)
    sp = np.asarray(sample_points, float).reshape(-1, 3)
    sn = np.asarray(sample_normals, float).reshape(-1, 3)
    if tp.shape != tn.shape or sp.shape != sn.shape or len(tp) == 0 or len(sp) == 0:
        raise InputError("targets/normals and samples/normals must be matching non-empty arrays")
    if model not in ("gaussian", "beta"):
        raise InputError(f"unknown deposition model {model!r}; choose 'gaussian' or 'beta'")
    for name, v in (("radius", radius), ("standoff", standoff), ("cutoff", cutoff)):
        if not (math.isfinite(v) and v > 0.0):
            raise InputError(f"{name} must be positive, got {v!r}")
    if not (reference_distance > 0.0 and rate >= 0.0 and beta > 1.0 and chunk >= 1):
        raise InputError("need reference_distance > 0, rate >= 0, beta > 1 and chunk >= 1")
    dw = np.broadcast_to(np.asarray(dwell, float), (len(tp),))
    if np.any(dw < 0.0) or not np.all(np.isfinite(dw)):
        raise InputError("dwell times must be finite and non-negative")
    tn = tn / np.linalg.norm(tn, axis=1, keepdims=True)
    sn = sn / np.linalg.norm(sn, axis=1, keepdims=True)
    gun = tp + standoff * tn
    axis = -tn
    h = float(reference_distance)
    search = cutoff * radius * max(1.0, standoff / h)
    tree_t = cKDTree(tp)
    out = np.zeros(len(sp))
    for lo in range(0, len(sp), chunk):
        block = sp[lo : lo + chunk]
        pairs = cKDTree(block).sparse_distance_matrix(tree_t, search, output_type="ndarray")
        if len(pairs) == 0:
            continue
        i, j = pairs["i"], pairs["j"]
        w = block[i] - gun[j]  # gun -> sample
        z = np.einsum("ij,ij->i", w, axis[j])  # along the spray axis
        ell = np.linalg.norm(w, axis=1)
        front = z > 1e-9 * h
        z_safe = np.where(front, z, 1.0)
        rho_vec = w - z_safe[:, None] * axis[j]
        rho_ref = h * np.linalg.norm(rho_vec, axis=1) / z_safe  # ρ' = h tan ψ
        cos_psi = z_safe / ell
        cos_g = -np.einsum("ij,ij->i", w, sn[lo + i]) / ell  # incidence on the sample
        f = _profile(rho_ref, radius, model, beta)
        val = dw[j] * rate * f * np.clip(cos_g, 0.0, None) * h * h / (ell * ell * cos_psi**3)
        val = np.where(front, val, 0.0)
        out[lo : lo + len(block)] += np.bincount(i, weights=val, minlength=len(block))
    values = out * 1000.0  # mm -> µm
    mean = float(values.mean())
    cv = float(values.std() / mean) if mean > 0.0 else float("nan")
    return Thickness(values, mean, float(values.min()), float(values.max()), cv)
