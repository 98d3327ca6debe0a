"""Result plumbing shared by all systems: JSON conversion and atomic file output.

Systems return plain dataclasses; :func:`to_jsonable` turns them (and numpy arrays,
enums, paths) into JSON types, and :func:`write_json` / :func:`atomic_write` write files
so that a failing run leaves nothing half-written.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np


def to_jsonable(obj: Any) -> Any:
    """Recursively convert dataclasses, numpy values, enums and paths to JSON types.

    Non-finite floats become ``None`` (JSON has no NaN).
    """
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, enum.Enum):
        return obj.value
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        f = float(obj)
        return f if math.isfinite(f) else None
    return obj


@contextmanager
def atomic_write(path: str | Path, mode: str = "w") -> Iterator[Any]:
    """Open a temporary file next to ``path``; it replaces ``path`` only on success.

    Text is written as UTF-8; the file gets the usual permissions (0666 minus umask).
    The parent folder is created if needed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    kwargs: dict[str, str] = {} if "b" in mode else {"encoding": "utf-8"}
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def dumps(obj: Any) -> str:
    """JSON text of ``obj`` (via :func:`to_jsonable`), indented."""
    return json.dumps(to_jsonable(obj), indent=2)


def write_json(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` as JSON atomically; returns the path."""
    with atomic_write(path) as fh:
        fh.write(dumps(obj) + "\n")
    return Path(path)
