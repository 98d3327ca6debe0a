"""Validators shared by every system's ``Options`` (and the CLI): each raises
:class:`~airis.errors.InputError` with ``param=`` the parameter's name, so the CLI can
show it as its flag.

Example:
    >>> require_finite("step", 0.03, lo=0.0, lo_open=True)
    0.03
    >>> require_int("seed", -1, lo=0)
    Traceback (most recent call last):
    ...
    airis.errors.InputError: seed: must be >= 0, got -1
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence

from airis.errors import InputError

#: the largest number of grid points, samples or cells a run may allocate unless a system
#: sets its own bound (about 1.6 GB of float64)
MAX_CELLS = 200_000_000


def require_finite(
    name: str,
    value: float,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """``value`` as a float, finite and inside [lo, hi] (open ends where asked)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"must be a number, got {value!r}", param=name)
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"must be finite, got {v}", param=name)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise InputError(f"must be {'>' if lo_open else '>='} {lo:g}, got {v:g}", param=name)
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise InputError(f"must be {'<' if hi_open else '<='} {hi:g}, got {v:g}", param=name)
    return v


def require_int(name: str, value: int, *, lo: int | None = None, hi: int | None = None) -> int:
    """``value`` as an int inside [lo, hi]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"must be an integer, got {value!r}", param=name)
    v = int(value)
    if lo is not None and v < lo:
        raise InputError(f"must be >= {lo}, got {v}", param=name)
    if hi is not None and v > hi:
        raise InputError(f"must be <= {hi}, got {v}", param=name)
    return v


def require_seed(value: int, name: str = "seed") -> int:
    """A seed for ``numpy.random.default_rng``: an integer in [0, 2**63)."""
    return require_int(name, value, lo=0, hi=2**63 - 1)


def require_choice(name: str, value: str, choices: Iterable[str]) -> str:
    """``value`` if it is one of ``choices`` (the message lists them)."""
    options = tuple(choices)
    if value not in options:
        raise InputError(f"must be one of {', '.join(options)}, got {value!r}", param=name)
    return value


def require_finite_vector(
    name: str, values: Sequence[float], *, size: int | None = None
) -> tuple[float, ...]:
    """A tuple of finite floats (of length ``size`` when given)."""
    vals = tuple(values)
    if size is not None and len(vals) != size:
        raise InputError(f"needs {size} values, got {len(vals)}", param=name)
    out = []
    for i, v in enumerate(vals):
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise InputError(f"value {i + 1} is not a number: {v!r}", param=name) from None
        if not math.isfinite(f):
            raise InputError(f"value {i + 1} must be finite, got {f}", param=name)
        out.append(f)
    return tuple(out)


def parse_floats(name: str, text: str, *, size: int | None = None) -> tuple[float, ...]:
    """Comma-separated finite floats (``"0.1,0.2"``), for list-valued flags."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    if not parts:
        raise InputError("no values given", param=name)
    return require_finite_vector(name, parts, size=size)


def require_size(name: str, count: float, *, limit: int = MAX_CELLS, what: str = "points") -> int:
    """Check a computed allocation size (grid points, samples) before allocating it."""
    if not math.isfinite(count) or count > limit:
        shown = "too many" if not math.isfinite(count) else f"{count:.3g}"
        raise InputError(f"would need {shown} {what}, more than the limit {limit:,}", param=name)
    return int(count)
