"""Plots of a planning run (PNG): path, errors, manipulabilities, α/β, joints and inputs
against their limits — the panels of the paper's Figs. 7-11 — and the Fig. 9 comparison."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from airis.core.plotting import pyplot as _plt
from airis.core.plotting import save_png


def _save(fig, path: Path) -> Path:
    return save_png(fig, path, dpi=100)


def plot_run(sc, res, path: str | Path, title: str = "") -> Path:
    """A 3×3 panel figure of one run."""
    plt = _plt()
    robot = sc.robot
    fig, ax = plt.subplots(3, 3, figsize=(15, 11))
    n = len(res.t)
    ee = np.array([robot.fk(q)[:3, 3] for q in res.q[:: max(1, n // 400)]])
    a = ax[0, 0]
    a.plot(sc.task.p[:, 0], sc.task.p[:, 1], "k--", lw=1, label="desired")
    a.plot(ee[:, 0], ee[:, 1], "tab:blue", lw=1.5, label="end-effector")
    a.plot(res.q[:, 0], res.q[:, 1], "tab:orange", lw=1, label="platform")
    a.set_aspect("equal")
    a.set_xlabel("x [m]")
    a.set_ylabel("y [m]")
    a.legend(fontsize=8)
    a.set_title("path (top view)")
    ax[0, 1].semilogy(res.t, np.maximum(res.position_error, 1e-12))
    ax[0, 1].set_title("position error [m]")
    ax[0, 2].semilogy(res.t, np.maximum(res.orientation_error, 1e-16))
    ax[0, 2].set_title("orientation error |e_O|")
    ax[1, 0].plot(res.t, res.omega_a / sc.omega_a_max, label="Ω̂_a")
    ax[1, 0].plot(res.t, res.omega_pa / sc.omega_pa_max, label="Ω̂_p+a")
    ax[1, 0].plot(res.t, res.omega_mm, label="Ω_MM")
    ax[1, 0].legend(fontsize=8)
    ax[1, 0].set_title("manipulabilities")
    ax[1, 1].plot(res.t, res.alpha, label="α")
    ax[1, 1].plot(res.t, res.beta, label="β")
    ax[1, 1].legend(fontsize=8)
    ax[1, 1].set_title("self-motion scaling")
    ax[1, 2].plot(res.t, res.d_elbow, label="d_elbow")
    ax[1, 2].plot(res.t, res.d_wrist, label="d_wrist (active)")
    ax[1, 2].axhline(0, color="r", lw=0.8)
    ax[1, 2].legend(fontsize=8)
    ax[1, 2].set_title("self-collision distances [m]")
    names = list(robot.joint_names)
    for i in range(3, len(names)):
        (line,) = ax[2, 0].plot(res.t, res.q[:, i], lw=1, label=names[i])
        for lim in (robot.lower[i], robot.upper[i]):
            if np.isfinite(lim) and abs(lim) < 4:
                ax[2, 0].axhline(lim, color=line.get_color(), lw=0.5, ls=":")
    ax[2, 0].legend(fontsize=7, ncol=2)
    ax[2, 0].set_title("lift and arm joints vs limits")
    u_rel = np.abs(res.u[:-1]) / robot.u_max
    ax[2, 1].plot(res.t[:-1], u_rel, lw=1)
    ax[2, 1].axhline(1, color="r", lw=0.8)
    ax[2, 1].set_title("|u_i| / u_i,max (inputs vs limits)")
    ax[2, 2].plot(res.t[:-1], res.u[:-1, :2], lw=1)
    ax[2, 2].set_title("platform inputs v_p [m/s], ω_p [rad/s]")
    for a in ax[1:, :].ravel():
        a.set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return _save(fig, Path(path))


def plot_fig9(runs: dict, omega_a_max: float, omega_pa_max: float, path: str | Path) -> Path:
    """Ω̂_a and Ω̂_{p+a} over time for each objective (paper Fig. 9)."""
    plt = _plt()
    fig, ax = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 3.4), sharey=True)
    for a, (name, res) in zip(np.atleast_1d(ax), runs.items(), strict=True):
        a.plot(res.t, res.omega_a / omega_a_max, label="Ω̂_a")
        a.plot(res.t, res.omega_pa / omega_pa_max, label="Ω̂_p+a")
        a.set_title(f"F = {name}" + ("" if res.feasible else " (fails)"))
        a.set_xlabel("t [s]")
    np.atleast_1d(ax)[0].legend(fontsize=8)
    return _save(fig, Path(path))


def write_replay_html(sc, res, path: str | Path, title: str = "") -> Path:
    """A self-contained 3-D replay (HTML) of a run: the arm as its joint skeleton from the
    platform frame to the end-effector, the platform box (the coal model's box, also for the
    paper's pairs), the desired path (dashed grey) and the end-effector path (blue)."""
    import pinocchio as pin

    from airis.mobile_manipulation.replay import box_corners, write_replay
    from airis.mobile_manipulation.self_collision import ITRI_PLATFORM_BOX

    robot = sc.robot
    m = robot.model.model
    d = m.createData()
    ee = m.frames[m.getFrameId(robot.ee_frame)]
    chain_ids = [int(j) for j in m.supports[ee.parentJoint] if j > 3]
    plat = m.getFrameId("platform")
    n = len(res.t)
    idx = np.unique(np.r_[np.linspace(0, n - 1, min(400, n)).astype(int)])
    chain, T_plat, tip = [], [], []
    for q in res.q[idx]:
        pin.framesForwardKinematics(m, d, q)
        pts = [d.oMf[plat].translation] + [d.oMi[j].translation for j in chain_ids]
        pts.append(d.oMf[m.getFrameId(robot.ee_frame)].translation)
        chain.append(np.array(pts))
        T_plat.append(d.oMf[plat].homogeneous)
        tip.append(pts[-1])
    lo, hi = ITRI_PLATFORM_BOX
    corners = box_corners(np.array(T_plat), np.array(lo), np.array(hi))
    return write_replay(
        path,
        res.t[idx],
        np.array(chain),
        boxes=[(corners, "#ff7f0e")],
        paths=[(sc.task.p, "#999999"), (np.array(tip), "#1f77b4")],
        title=title or f"{sc.name} replay",
    )
