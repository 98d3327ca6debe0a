"""Self-contained 3-D replays: one HTML file (no network, no external scripts) that plays a
robot's motion as a stick figure with boxes and paths, orbit/zoom with the mouse.

The page embeds the sampled geometry as JSON and draws it on a 2-D canvas with its own
small perspective projection, so it opens offline in any browser. It is a viewer for
checking a motion, not a renderer: links are lines of a given width, bodies are box
wireframes.

Example:
    >>> import numpy as np, tempfile, pathlib
    >>> chain = np.zeros((2, 3, 3)); chain[:, 1, 2] = 1.0; chain[:, 2, 0] = [0.5, 0.6]
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "r.html"
    >>> _ = write_replay(out, np.array([0.0, 1.0]), chain)
    >>> "<canvas" in out.read_text()
    True
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from airis.core.results import atomic_write

_PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>__TITLE__</title>
<style>
body{font-family:sans-serif;margin:0;background:#fafafa;overflow:hidden}
#bar{padding:6px 10px;display:flex;gap:10px;align-items:center}
canvas{display:block;background:#fff;border-top:1px solid #ddd}
#t{width:40em}
</style></head><body>
<div id="bar"><b>__TITLE__</b><button id="play">pause</button>
<input id="t" type="range" min="0" value="0"><span id="lbl"></span>
<span style="color:#777">drag: orbit, wheel: zoom</span></div>
<canvas id="c"></canvas>
<script>
const D = __DATA__;
const cv = document.getElementById("c"), ctx = cv.getContext("2d");
const slider = document.getElementById("t"), lbl = document.getElementById("lbl");
slider.max = D.t.length - 1;
let az = -0.9, el = 0.45, zoom = 1.0, k = 0, playing = true, drag = null;
function resize(){ cv.width = window.innerWidth;
  cv.height = window.innerHeight - document.getElementById("bar").offsetHeight - 2; }
window.addEventListener("resize", resize); resize();
const c0 = D.center, R = D.radius;
function proj(p){
  const x = p[0]-c0[0], y = p[1]-c0[1], z = p[2]-c0[2];
  const ca = Math.cos(az), sa = Math.sin(az), ce = Math.cos(el), se = Math.sin(el);
  const xr = ca*x - sa*y, yr = sa*x + ca*y;
  const depth = ce*yr + se*z, up = -se*yr + ce*z;
  const f = 3*R/(3*R + depth);
  const s = zoom*Math.min(cv.width, cv.height)/(2.4*R);
  return [cv.width/2 + s*f*xr, cv.height/2 - s*f*up];
}
function line(pts, color, width){
  ctx.strokeStyle = color; ctx.lineWidth = width; ctx.beginPath();
  pts.forEach((p, i) => { const q = proj(p);
    if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
  ctx.stroke();
}
const E = [[0,1],[1,3],[3,2],[2,0],[4,5],[5,7],[7,6],[6,4],[0,4],[1,5],[2,6],[3,7]];
function draw(){
  ctx.clearRect(0, 0, cv.width, cv.height);
  const g = D.grid;  // ground grid
  for (let i = 0; i <= 10; i++){
    const a = g[0] + (g[2]-g[0])*i/10, b = g[1] + (g[3]-g[1])*i/10;
    line([[a, g[1], 0], [a, g[3], 0]], "#eee", 1); line([[g[0], b, 0], [g[2], b, 0]], "#eee", 1);
  }
  for (const p of D.paths) line(p.points, p.color, 1.5);
  for (const b of D.boxes){
    const c = b.corners[k];
    for (const e of E) line([c[e[0]], c[e[1]]], b.color, 1.5);
  }
  line(D.chain[k], "#1f77b4", 6);
  for (const p of D.chain[k]){ const q = proj(p); ctx.fillStyle = "#d62728";
    ctx.beginPath(); ctx.arc(q[0], q[1], 3.5, 0, 6.3); ctx.fill(); }
  lbl.textContent = "t = " + D.t[k].toFixed(2) + " s";
  slider.value = k;
}
slider.oninput = () => { k = +slider.value; draw(); };
document.getElementById("play").onclick = (e) => { playing = !playing;
  e.target.textContent = playing ? "pause" : "play"; };
cv.onmousedown = (e) => { drag = [e.clientX, e.clientY]; };
window.onmouseup = () => { drag = null; };
window.onmousemove = (e) => { if (!drag) return; az -= (e.clientX-drag[0])*0.01;
  el = Math.max(-1.5, Math.min(1.5, el + (e.clientY-drag[1])*0.01));
  drag = [e.clientX, e.clientY]; draw(); };
cv.onwheel = (e) => { e.preventDefault(); zoom *= Math.exp(-e.deltaY*0.001); draw(); };
let last = performance.now();
function tick(now){
  if (playing && now - last > 1000*D.dt){ k = (k + 1) % D.t.length; last = now; draw(); }
  requestAnimationFrame(tick);
}
draw(); requestAnimationFrame(tick);
</script></body></html>
"""


def box_corners(T_world_box: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The 8 corners (…, 8, 3) of a box given by its corners in its own frame, moved by
    ``T_world_box`` (…, 4, 4); corner i has x from bit 2, y from bit 1, z from bit 0."""
    lo, hi = np.asarray(lower, float), np.asarray(upper, float)
    c = np.array([[(hi if i & 4 else lo)[0], (hi if i & 2 else lo)[1], (hi if i & 1 else lo)[2]]
                  for i in range(8)])  # fmt: skip
    T = np.asarray(T_world_box, float)
    return np.einsum("...ij,kj->...ki", T[..., :3, :3], c) + T[..., None, :3, 3]


def write_replay(
    path: str | Path,
    t: np.ndarray,
    chain: np.ndarray,
    *,
    boxes: list[tuple[np.ndarray, str]] | None = None,
    paths: list[tuple[np.ndarray, str]] | None = None,
    title: str = "airis replay",
    max_frames: int = 400,
) -> Path:
    """Write a self-contained HTML replay.

    Args:
        path: output ``.html`` file (written atomically).
        t: frame times (T,) [s].
        chain: the robot's skeleton per frame (T, k, 3) [m]: points joined by one line
            (e.g. joint origins from the base to the end-effector).
        boxes: ``(corners (T, 8, 3) from :func:`box_corners`, colour)`` per moving box.
        paths: ``(points (N, 3), colour)`` per static path (e.g. desired and actual).
        title: page title.
        max_frames: frames kept (evenly subsampled, last frame included).

    Returns:
        ``path``.
    """
    t = np.asarray(t, dtype=float)
    chain = np.asarray(chain, dtype=float)
    if chain.ndim != 3 or chain.shape[0] != len(t) or chain.shape[2] != 3 or len(t) < 1:
        raise ValueError(f"chain must be (T, k, 3) with T = len(t), got {chain.shape}")
    idx = np.unique(np.r_[np.linspace(0, len(t) - 1, min(max_frames, len(t))).astype(int)])
    boxes = boxes or []
    paths = paths or []
    pts = [chain[idx].reshape(-1, 3)] + [b[0][idx].reshape(-1, 3) for b in boxes]
    pts += [np.asarray(p, float).reshape(-1, 3) for p, _ in paths]
    allp = np.vstack(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    center = 0.5 * (lo + hi)
    radius = max(float(np.linalg.norm(hi - lo)) / 2, 1e-3)
    dt = float(np.median(np.diff(t[idx]))) if len(idx) > 1 else 0.1
    data = {
        "t": np.round(t[idx], 4).tolist(),
        "dt": min(max(dt, 0.02), 0.2),
        "chain": np.round(chain[idx], 4).tolist(),
        "boxes": [{"corners": np.round(c[idx], 4).tolist(), "color": col} for c, col in boxes],
        "paths": [
            {"points": np.round(np.asarray(p, float), 4).tolist(), "color": col} for p, col in paths
        ],
        "center": center.tolist(),
        "radius": radius,
        "grid": [float(lo[0]) - 0.5, float(lo[1]) - 0.5, float(hi[0]) + 0.5, float(hi[1]) + 0.5],
    }
    html = _PAGE.replace("__TITLE__", _escape(title)).replace(
        "__DATA__", json.dumps(data, separators=(",", ":"))
    )
    path = Path(path)
    with atomic_write(path) as fh:
        fh.write(html)
    return path


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
