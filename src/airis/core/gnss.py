"""WGS84 geodesy (LLA ↔ ECEF ↔ local ENU) and a GNSS receiver model.

**Geodesy.** WGS84: a = 6378137 m, f = 1/298.257223563, e² = f (2 − f).
``lla_to_ecef`` is the closed form ((N + h) cos φ cos λ, (N + h) cos φ sin λ,
(N (1 − e²) + h) sin φ), N = a / √(1 − e² sin² φ). ``ecef_to_lla`` starts from the
latitude of the ellipsoid point (exact at h = 0) and iterates φ ← atan2(z + e² N(φ) sin φ, p)
(contraction factor ≈ e² a/(a + h); six fixed iterations reach rounding, a few nm of ECEF,
for heights from −2000 km out to geostationary orbit), with the height
h = p cos φ + z sin φ − a √(1 − e² sin² φ), which is stable at the poles too.
ENU at an origin (φ0, λ0): east (−sin λ0, cos λ0, 0), north (−sin φ0 cos λ0,
−sin φ0 sin λ0, cos φ0), up = the ellipsoid normal. ``lla_to_enu`` evaluates
R_enu_ecef (x − x0) from the angle and height differences (no 6 400 km cancellation) and
``enu_to_lla`` refines its ECEF answer by one Newton step, so ENU → LLA → ENU is exact to
the rounding of degrees (< 1e-9 m near a scene origin below 128° longitude; ECEF itself
rounds to ≈ 1e-9 m, so LLA → ECEF → LLA is exact to a few nm). The simulator's world frame
is ENU at the scene's ``gps.origin_lla``.

**Receiver** (:class:`GnssModel`, the issue's 5 Hz GPS): a fix of the antenna position
with per-axis ENU errors e_k = w_k + b_k: white w ~ N(0, diag(σ_h², σ_h², σ_v²)) and a
first-order Gauss–Markov bias per axis (σ_b 0.5 m, τ 30 s) discretised exactly,
b_k+1 = φ b_k + σ_b √(1 − φ²) N(0, 1), φ = exp(−Δt/τ), started from its stationary law
b_0 ~ N(0, σ_b²). The fix reports ``var_enu`` = (σ_h², σ_h², σ_v²), the white part only,
as a receiver's covariance does. The issue's "GPS error std within 10 % of σ" is
tested per part (``tests/core/test_gnss.py``): the white part against σ_h, σ_v; the bias
against σ_b and its correlation against φ; the total error against √(σ² + σ_b²); and σ
recovered from the fixes alone via the first differences of the error, whose variance is
2σ² + 2σ_b²(1 − φ) ≈ 2σ².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite
from airis.core.pose_spline import PoseSpline

__all__ = [
    "WGS84_A",
    "WGS84_E2",
    "WGS84_F",
    "GnssErrors",
    "GnssFixes",
    "GnssModel",
    "ecef_to_enu_rotation",
    "ecef_to_lla",
    "enu_to_lla",
    "lla_to_ecef",
    "lla_to_enu",
    "simulate_gnss",
]

#: WGS84 semi-major axis [m]
WGS84_A = 6378137.0
#: WGS84 flattening [-]
WGS84_F = 1.0 / 298.257223563
#: WGS84 first eccentricity squared [-]
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)

_ITERATIONS = 6


def _lla(lla: np.ndarray) -> np.ndarray:
    lla = np.asarray(lla, dtype=float)
    if lla.shape[-1:] != (3,):
        raise ValueError(f"lla must have shape (..., 3), got {lla.shape}")
    return lla


def lla_to_ecef(lla: np.ndarray) -> np.ndarray:
    """Geodetic (lat [deg], lon [deg], h [m]) (..., 3) → ECEF (..., 3) [m]."""
    lla = _lla(lla)
    lat = np.radians(lla[..., 0])
    lon = np.radians(lla[..., 1])
    h = lla[..., 2]
    s, c = np.sin(lat), np.cos(lat)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * s * s)
    return np.stack(
        [(n + h) * c * np.cos(lon), (n + h) * c * np.sin(lon), (n * (1.0 - WGS84_E2) + h) * s],
        axis=-1,
    )


def ecef_to_lla(ecef: np.ndarray) -> np.ndarray:
    """ECEF (..., 3) [m] → geodetic (lat [deg], lon [deg], h [m]) (..., 3)."""
    ecef = np.asarray(ecef, dtype=float)
    if ecef.shape[-1:] != (3,):
        raise ValueError(f"ecef must have shape (..., 3), got {ecef.shape}")
    x, y, z = ecef[..., 0], ecef[..., 1], ecef[..., 2]
    p = np.hypot(x, y)
    lat = np.arctan2(z, p * (1.0 - WGS84_E2))  # exact on the ellipsoid (h = 0)
    for _ in range(_ITERATIONS):
        s = np.sin(lat)
        n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * s * s)
        lat = np.arctan2(z + WGS84_E2 * n * s, p)
    s, c = np.sin(lat), np.cos(lat)
    h = p * c + z * s - WGS84_A * np.sqrt(1.0 - WGS84_E2 * s * s)
    return np.stack([np.degrees(lat), np.degrees(np.arctan2(y, x)), h], axis=-1)


def ecef_to_enu_rotation(origin_lla: np.ndarray) -> np.ndarray:
    """Rotation ``R_enu_ecef`` (3, 3) at ``origin_lla`` (3,): rows east, north, up."""
    origin = _lla(origin_lla).reshape(3)
    lat, lon = math.radians(origin[0]), math.radians(origin[1])
    sl, cl = math.sin(lat), math.cos(lat)
    so, co = math.sin(lon), math.cos(lon)
    return np.array([[-so, co, 0.0], [-sl * co, -sl * so, cl], [cl * co, cl * so, sl]])


def lla_to_enu(lla: np.ndarray, origin_lla: np.ndarray) -> np.ndarray:
    """Geodetic (..., 3) [deg, deg, m] → ENU at ``origin_lla`` (..., 3) [m].

    Computed from the differences φ − φ0, λ − λ0, h − h0 (sum-to-product forms), not as a
    difference of two ECEF vectors of 6 400 km, so the result carries no cancellation
    error (≈ 1e-16 of the distance instead of ≈ 1e-9 m).
    """
    lla = _lla(lla)
    o = _lla(origin_lla).reshape(3)
    lat0 = math.radians(o[0])
    s0, c0 = math.sin(lat0), math.cos(lat0)
    w0 = math.sqrt(1.0 - WGS84_E2 * s0 * s0)
    n0 = WGS84_A / w0
    lat = np.radians(lla[..., 0])
    dlat = np.radians(lla[..., 0] - o[0])
    dlon = np.radians(lla[..., 1] - o[1])
    h, dh = lla[..., 2], lla[..., 2] - o[2]
    s, c = np.sin(lat), np.cos(lat)
    half_sum, half_diff = 0.5 * (lat + lat0), np.sin(0.5 * dlat)
    ds = 2.0 * np.cos(half_sum) * half_diff  # sin φ − sin φ0
    dc = -2.0 * np.sin(half_sum) * half_diff  # cos φ − cos φ0
    w = np.sqrt(1.0 - WGS84_E2 * s * s)
    n = WGS84_A / w
    dn = WGS84_A * WGS84_E2 * np.sin(lat + lat0) * np.sin(dlat) / (w * w0 * (w + w0))  # N − N0
    # the point in ECEF axes turned by λ0 about z, minus the origin: (dx, east, dz)
    rho = (n + h) * c  # distance from the polar axis
    dx = -2.0 * rho * np.sin(0.5 * dlon) ** 2 + (dn + dh) * c + (n0 + o[2]) * dc
    east = rho * np.sin(dlon)
    dz = (1.0 - WGS84_E2) * (dn * s + n0 * ds) + dh * s + o[2] * ds
    return np.stack([east, -s0 * dx + c0 * dz, c0 * dx + s0 * dz], axis=-1)


def enu_to_lla(enu: np.ndarray, origin_lla: np.ndarray) -> np.ndarray:
    """ENU at ``origin_lla`` (..., 3) [m] → geodetic (..., 3) [deg, deg, m].

    Through ECEF, then one Newton step on :func:`lla_to_enu` (local radii of curvature
    M + h, (N + h) cos φ), so that the round trip ENU → LLA → ENU is exact to the
    rounding of latitude and longitude in degrees (< 1e-9 m below 128° longitude).
    """
    enu = np.asarray(enu, dtype=float)
    if enu.shape[-1:] != (3,):
        raise ValueError(f"enu must have shape (..., 3), got {enu.shape}")
    o = _lla(origin_lla).reshape(3)
    R0 = ecef_to_enu_rotation(o)
    lla = ecef_to_lla(enu @ R0 + lla_to_ecef(o))
    # residual in the origin's ENU → ECEF → the point's own ENU → (dλ, dφ, dh)
    d_ecef = (enu - lla_to_enu(lla, o)) @ R0
    lat, lon = np.radians(lla[..., 0]), np.radians(lla[..., 1])
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    de = -so * d_ecef[..., 0] + co * d_ecef[..., 1]
    dn = -sl * (co * d_ecef[..., 0] + so * d_ecef[..., 1]) + cl * d_ecef[..., 2]
    du = cl * (co * d_ecef[..., 0] + so * d_ecef[..., 1]) + sl * d_ecef[..., 2]
    w2 = 1.0 - WGS84_E2 * sl * sl
    n = WGS84_A / np.sqrt(w2)
    m = n * (1.0 - WGS84_E2) / w2
    h = lla[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        dlon = np.where(cl > 1e-12, de / ((n + h) * cl), 0.0)
    return np.stack(
        [
            lla[..., 0] + np.degrees(dn / (m + h)),
            lla[..., 1] + np.degrees(dlon),
            h + du,
        ],
        axis=-1,
    )


@dataclass(frozen=True)
class GnssModel:
    """GNSS receiver errors and rate (defaults: the issue's 5 Hz GPS).

    Attributes:
        rate_hz: fix rate [Hz].
        sigma_h: horizontal white-noise std per axis (east, north) [m].
        sigma_v: vertical white-noise std [m].
        bias_sigma: stationary std of the Gauss–Markov bias per axis [m].
        bias_tau: correlation time of the bias [s].
    """

    rate_hz: float = 5.0
    sigma_h: float = 1.2
    sigma_v: float = 2.5
    bias_sigma: float = 0.5
    bias_tau: float = 30.0

    def __post_init__(self) -> None:
        require_finite("gps.rate_hz", self.rate_hz, lo=0.0, lo_open=True)
        require_finite("gps.sigma_h", self.sigma_h, lo=0.0)
        require_finite("gps.sigma_v", self.sigma_v, lo=0.0)
        require_finite("gps.bias_sigma", self.bias_sigma, lo=0.0)
        require_finite("gps.bias_tau", self.bias_tau, lo=0.0, lo_open=True)

    @property
    def sigma_enu(self) -> np.ndarray:
        """White-noise std per ENU axis (3,) [m]."""
        return np.array([self.sigma_h, self.sigma_h, self.sigma_v])

    @property
    def phi(self) -> float:
        """Gauss–Markov transition factor exp(−Δt/τ) per fix [-]."""
        return math.exp(-1.0 / (self.rate_hz * self.bias_tau))

    def sample_errors(self, n: int, rng: np.random.Generator) -> GnssErrors:
        """Draw the ENU errors of ``n`` consecutive fixes (what :func:`simulate_gnss` adds)."""
        from scipy.signal import lfilter  # lazy: scipy.signal is slow to import

        white = rng.standard_normal((n, 3)) * self.sigma_enu
        drive = rng.standard_normal((n, 3)) * self.bias_sigma
        phi = self.phi
        bias = np.empty((n, 3))
        if n:
            bias[0] = drive[0]
            q = math.sqrt(1.0 - phi * phi)
            # exact first-order GM recursion, b_k = φ b_k-1 + √(1−φ²) σ_b ν_k, as a filter
            bias[1:] = lfilter([q], [1.0, -phi], drive[1:], axis=0, zi=phi * drive[:1])[0]
        return GnssErrors(white, bias)


class GnssErrors(NamedTuple):
    """ENU error parts of consecutive fixes."""

    white: np.ndarray  #: white noise (N, 3) [m]
    bias: np.ndarray  #: Gauss–Markov bias (N, 3) [m]


@dataclass(frozen=True, eq=False)
class GnssFixes:
    """GNSS fixes.

    Attributes:
        t: stamps (N,) [s].
        lla: latitude [deg], longitude [deg], ellipsoidal height [m] (N, 3).
        var_enu: diagonal ENU variances of each fix (N, 3) [m²].
    """

    t: np.ndarray
    lla: np.ndarray
    var_enu: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        lla = np.asarray(self.lla, dtype=float)
        var = np.asarray(self.var_enu, dtype=float)
        if t.ndim != 1 or lla.shape != (t.size, 3) or var.shape != (t.size, 3):
            raise ValueError(
                f"t (N,), lla (N, 3) and var_enu (N, 3) expected, got {t.shape}, "
                f"{lla.shape}, {var.shape}"
            )
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "lla", lla)
        object.__setattr__(self, "var_enu", var)

    @property
    def n(self) -> int:
        """Number of fixes."""
        return int(self.t.shape[0])


def simulate_gnss(
    spline: PoseSpline,
    t_start: float,
    t_end: float,
    origin_lla: np.ndarray,
    model: GnssModel,
    rng: np.random.Generator | None,
    antenna: np.ndarray = (0.0, 0.0, 0.0),
    noise: bool = True,
) -> GnssFixes:
    """Fixes of the antenna at ``model.rate_hz`` on [t_start, t_end].

    The world frame is ENU at ``origin_lla``. Fix k is stamped t_start + k/rate (the
    last at or before ``t_end``); its errors are ``model.sample_errors(n, rng)`` summed.

    Args:
        spline: motion of L1 in the world.
        t_start: first stamp [s].
        t_end: last stamp bound [s].
        origin_lla: geodetic origin of the world frame (3,) [deg, deg, m].
        model: receiver model.
        rng: generator for the errors (may be None when ``noise`` is False).
        antenna: antenna position in L1 (3,) [m].
        noise: add the errors (False: exact fixes).

    Returns:
        The fixes.
    """
    n = math.floor((t_end - t_start) * model.rate_hz + 1e-9) + 1
    t = t_start + np.arange(n) / model.rate_hz
    R, p = spline.pose(t)
    enu = p + R @ np.asarray(antenna, dtype=float)
    if noise:
        if rng is None:
            raise ValueError("noisy fixes need a seeded rng")
        err = model.sample_errors(n, rng)
        enu = enu + err.white + err.bias
    var = np.broadcast_to(model.sigma_enu**2, (n, 3)).copy()
    return GnssFixes(t, enu_to_lla(enu, origin_lla), var)
