"""A small self-contained HTML report builder (tables, notes, embedded PNG plots).

Example:
    >>> r = Report("demo")
    >>> r.heading("Table 2")
    >>> r.table(["run", "ours"], [["A1", 0.07]])
    >>> "<table" in r.html()
    True
"""

from __future__ import annotations

import base64
import html
from dataclasses import dataclass, field
from pathlib import Path

from airis.core.results import atomic_write

_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:0.92em}
th,td{border:1px solid #bbb;padding:4px 8px;text-align:right}
th{background:#eee} td:first-child,th:first-child{text-align:left}
.note{background:#fff8e0;border-left:4px solid #e0b000;padding:0.5em 1em}
.bad{color:#b00000;font-weight:bold} .ok{color:#006000}
img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}
code{background:#f4f4f4;padding:0 3px}
"""


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.3e}"
    return html.escape(str(v))


@dataclass
class Report:
    """Accumulates HTML blocks; :meth:`write` produces one self-contained file."""

    title: str
    blocks: list[str] = field(default_factory=list)

    def heading(self, text: str, level: int = 2) -> None:
        self.blocks.append(f"<h{level}>{html.escape(text)}</h{level}>")

    def paragraph(self, text: str, *, note: bool = False, raw: bool = False) -> None:
        body = text if raw else html.escape(text)
        cls = ' class="note"' if note else ""
        self.blocks.append(f"<p{cls}>{body}</p>")

    def table(self, headers: list[str], rows: list[list], *, caption: str = "") -> None:
        head = "".join(f"<th>{html.escape(h)}</th>" for h in headers)
        body = "".join(
            "<tr>" + "".join(f"<td>{_fmt(v)}</td>" for v in row) + "</tr>" for row in rows
        )
        cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        self.blocks.append(f"<table>{cap}<tr>{head}</tr>{body}</table>")

    def error(self, text: str) -> None:
        """A red error line (a system that failed in ``airis reproduce``)."""
        self.blocks.append(f'<p class="bad">error: {html.escape(text)}</p>')

    def image(self, png: str | Path, alt: str = "") -> None:
        data = base64.b64encode(Path(png).read_bytes()).decode()
        self.blocks.append(f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"/>')

    def html(self) -> str:
        return (
            "<!DOCTYPE html><html><head><meta charset='utf-8'>"
            f"<title>{html.escape(self.title)}</title><style>{_CSS}</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1>" + "\n".join(self.blocks) + "</body></html>"
        )

    def write(self, path: str | Path) -> Path:
        with atomic_write(path) as fh:
            fh.write(self.html())
        return Path(path)
