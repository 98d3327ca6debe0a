"""The one way airis makes figures: matplotlib on the Agg backend (imported lazily, no
display needed) and PNGs written atomically, so a failing run leaves no half-written file."""

from __future__ import annotations

from pathlib import Path

from airis.core.results import atomic_write


def single_figure(path: str | Path) -> bool:
    """The ``--plot`` rule every system follows: a path ending in ``.png`` is the one main
    figure; any other path is a folder for all of them."""
    return Path(path).suffix.lower() == ".png"


def pyplot():
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: str | Path, *, dpi: int = 100, tight: bool = True) -> Path:
    """Write ``fig`` to ``path`` as PNG atomically (parent folders created) and close it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=dpi, bbox_inches="tight" if tight else None)
    pyplot().close(fig)
    return path
