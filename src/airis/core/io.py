"""The one way airis reads a user's file, and finds a shipped one.

Every text or binary input (maps, meshes, trajectories, cells, models, URDFs) is read
through :func:`read_text` / :func:`read_bytes`: a missing file, a folder, a permission
problem, binary content where text is expected or an empty file becomes one
:class:`~airis.errors.InputError` that names the file, never a traceback.
:func:`parse_errors` does the same for a third-party parser's exceptions, and
:func:`data_path` resolves the files shipped in ``airis/data``.

Example:
    >>> data_path("planning", "map1.yaml").name
    'map1.yaml'
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from importlib import resources
from pathlib import Path

from airis.errors import InputError


def data_path(*parts: str) -> Path:
    """A file or folder shipped in ``airis/data`` (``data_path("planning", "map1.yaml")``)."""
    return Path(str(resources.files("airis").joinpath("data", *parts)))


def shipped_or_path(
    name_or_path: str | Path, shipped: tuple[str, ...], system: str, what: str
) -> Path:
    """A shipped YAML (``data/<system>/<name>.yaml`` for a name in ``shipped``) or the
    user's file; anything else that is neither a ``.yaml`` path nor an existing file is an
    :class:`InputError` (``param=what``) naming the valid choices."""
    text = str(name_or_path)
    if text in shipped:
        return data_path(system, f"{text}.yaml")
    path = Path(text)
    if path.suffix.lower() not in (".yaml", ".yml") and not path.exists():
        valid = f"{shipped[0]}..{shipped[-1]}" if len(shipped) > 3 else ", ".join(shipped)
        raise InputError(f"unknown {what} {text!r}; valid: {valid} or a {what} .yaml file",
                         param=what)  # fmt: skip
    return path


def read_bytes(path: str | Path, *, allow_empty: bool = False) -> bytes:
    """The bytes of a user's file.

    Raises:
        InputError: missing, a folder, unreadable, or empty (unless ``allow_empty``),
            naming the file.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_dir() and not path.is_file():
            raise InputError("not a regular file (a device, pipe or socket)", path)
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except IsADirectoryError:
        raise InputError("is a directory, expected a file", path) from None
    except PermissionError:
        raise InputError("permission denied", path) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", path) from None
    if not data and not allow_empty:
        raise InputError("the file is empty", path)
    return data


def read_text(path: str | Path, *, allow_empty: bool = False) -> str:
    """The UTF-8 text of a user's file.

    Raises:
        InputError: as :func:`read_bytes`, or binary content (NUL bytes or not UTF-8).
    """
    path = Path(path)
    data = read_bytes(path, allow_empty=allow_empty)
    if b"\x00" in data:
        raise InputError("binary data in a text file", path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not a UTF-8 text file (byte {exc.start})", path) from None
    if not text.strip() and not allow_empty:
        raise InputError("the file holds only white space", path)
    return text.removeprefix("\ufeff")


@contextmanager
def parse_errors(path: str | Path, what: str) -> Iterator[None]:
    """Turn any exception a third-party parser raises into one InputError naming ``path``.

    Use around a call into a parser (YAML, a mesh loader, a URDF parser) whose own error
    types are not airis's: ``with parse_errors(path, "YAML"): yaml.safe_load(text)``.
    AirisErrors pass through unchanged.
    """
    from airis.errors import AirisError

    try:
        yield
    except AirisError:
        raise
    except (MemoryError, RecursionError):
        raise InputError(f"malformed {what}: too large or too deeply nested", path) from None
    except Exception as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        if len(msg) > 160:
            msg = msg[:157] + "..."
        raise InputError(f"malformed {what}: {msg}", path) from None
