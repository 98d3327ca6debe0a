"""Tabular Q-learning for mapless lidar navigation: paper 03 (Ribeiro et al., CHARMIE,
Sec. 2.2.3, the reinforcement-learning paragraph and Fig. 12; its refs. [54, 55]).

The paper: "The reinforcement learning setup consists of an agent (CHARMIE motion
platform) interacting with the environment ... in discrete timesteps. At each timestep,
the agent receives an observation, takes an action and receives a scalar reward. The agent
uses its sensory information, the 2D LiDAR, to navigate towards the target position"; a
differential robot learns three mazes, the first from scratch, the next two from the
previous maze's knowledge. It gives no state, action or reward definition and no
hyper-parameters: everything below is our choice, named in :class:`QParams`. ERRATA 03
lists nothing about it.

**Robot.** A disc of ``robot_radius`` (differential drive, as Fig. 12's robot) at pose
(x, y, yaw). Actions: 0 forward by ``step_length`` [m]; 1 turn left by ``turn_angle``
[rad], then forward by ``turn_step`` [m]; 2 the same to the right. (Turning in place,
``turn_step=0``, lets the agent learn to spin safely forever instead of exploring: with it
no seed we tried learnt even maze 1.)

**State.** The lidar (:func:`airis.core.lidar2d.cast`, a coarse exact
:class:`~airis.core.lidar2d.LidarModel`: ``lidar_fov``, ``lidar_beams``) is split into
``sectors`` equal groups of consecutive beams, right to left; each sector's shortest range
falls in one of ``len(distance_edges) + 1`` bins (no return = the farthest bin). The goal
bearing β = wrap(atan2(goal − xy) − yaw) falls in one of ``bearing_bins`` bins centred on
0 (bin 0 holds |β| < π / bearing_bins), and the goal distance in one of
``len(goal_distance_edges) + 1`` bins (none by default). The state index is the mixed-radix
number of these digits (sectors first); the table is (n_states, 3).

**Collision.** The robot collides when the distance from its centre to the nearest
occupied cell (the closed square of the cell; occupancy ≥ 65, the lidar's threshold) is
≤ ``robot_radius`` (touching counts), or when its centre leaves the map. A Euclidean
distance transform of the free cells (scipy) bounds that distance from below (the nearest
occupied centre's distance minus √2 · res); only when the bound is ≤ the radius are the
occupied squares of the nearby window measured exactly. A forward step is shorter than
2 · radius + the thinnest wall, so a disc cannot jump a wall between two checked poses.

**Reward** (per step, in this order): ``goal_reward`` and the episode ends when the
centre is within ``goal_radius`` of the goal; ``collision_reward`` and the episode ends on
a collision (the robot stays where it was); otherwise ``step_reward`` +
``progress_gain`` · (d_before − d_after), d the distance to the goal [m]: by default
(``progress="geodesic"``, ours) the shortest collision-free route on the grid
(:func:`geodesic_field`: Dijkstra over the cells where the disc fits), else the straight
line (``euclidean``, the first version's). The route distance is the environment's (the
reward), never the agent's: the state stays mapless, lidar and goal only, as the paper's
"mapless motion planner". It is a potential-based shaping (Ng et al. 1999: the optimal
policy is unchanged), and it matters: the straight-line progress punishes every detour, and
maze 3's second corridor leads 6 m away from the goal, so with it maze 3 was never learnt
(1 success in 300 episodes, seed 1) and maze 2 only with transfer.

**Learning.** Q(s, a) ← Q(s, a) + α [r + γ max_a' Q(s', a') − Q(s, a)] (Watkins; the max
term is dropped at a terminal step: :func:`q_update`). ε-greedy: ε_k = max(ε_min,
ε_0 · decay^k) in episode k; greedy ties are broken uniformly at random by the seeded rng.
Every episode starts at the maze's start pose and lasts at most ``max_steps`` steps.
Transfer (Fig. 12's second and third mazes) starts from a copy of the previous table: the
state space does not depend on the maze, so the table is reused as is.

**Fig. 12** (:func:`fig12_curves`, ours: the paper shows trajectories, not curves): per
maze, the windowed success rate and the return per episode, with and without transfer.
Measured with the defaults (seeds 1, 2, 3; episodes until the 20-episode success rate
reaches 30 %, transfer vs scratch): maze 1 69/64/65; maze 2 102/145, 80/136, 82/121;
maze 3 144/261, 152/186, 212/214. Maze 3's greedy policy after 300 episodes still loops in
its third corridor for most seeds (state aliasing); ``goal_distance_edges=(2, 4, 6)`` makes
it reach the goal (3 of 3 seeds) but then transfer no longer speeds maze 3 up.

Example:
    >>> from airis.service_robot.mazes import maze
    >>> t = train(maze("maze1"), QParams(episodes=5, max_steps=20), seed=0)
    >>> t.q_table.shape, len(t.episode_returns)
    ((1944, 3), 5)
"""

from __future__ import annotations

import itertools
import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.ndimage import distance_transform_edt

from airis.core.checks import require_choice, require_finite, require_int, require_seed
from airis.core.lidar2d import LidarModel, cast, occupied_mask
from airis.errors import InputError

__all__ = [
    "ACTIONS",
    "PROGRESS_KINDS",
    "Curriculum",
    "CurriculumJob",
    "DiscCollider",
    "Fig12Curves",
    "MazeCurves",
    "QParams",
    "Rollout",
    "Training",
    "discretise",
    "episodes_to_rate",
    "geodesic_field",
    "greedy_rollout",
    "q_update",
    "run_curriculum",
    "train",
]

log = logging.getLogger(__name__)

#: action names by index
ACTIONS = ("forward", "left", "right")
#: how the shaping reward measures progress (:class:`QParams`.progress)
PROGRESS_KINDS = ("geodesic", "euclidean")


def _edges(name: str, values) -> tuple[float, ...]:
    vals = tuple(
        require_finite(f"{name}[{i}]", v, lo=0.0, lo_open=True) for i, v in enumerate(values)
    )
    if any(b <= a for a, b in itertools.pairwise(vals)):
        raise InputError("must be strictly increasing", param=name)
    return vals


@dataclass(frozen=True)
class QParams:
    """Robot, state, reward and learning parameters (module docstring).

    Attributes:
        robot_radius: robot disc radius [m].
        step_length: forward step [m].
        turn_angle: turn of a turning step [rad].
        turn_step: forward motion of a turning step, after the turn [m] (0: in place).
        lidar_fov: field of view [rad] (the URG-04LX's 240°).
        lidar_beams: beams over the field of view (a multiple of ``sectors``).
        sectors: lidar sectors in the state.
        distance_edges: sector range bin edges [m], increasing.
        bearing_bins: goal bearing bins over 2π.
        goal_distance_edges: goal distance bin edges [m] (empty: no distance digit).
        goal_radius: the goal is reached within this distance of its centre [m].
        goal_reward: reward on reaching the goal.
        collision_reward: reward on a collision.
        step_reward: reward of every other step (a cost: negative).
        progress_gain: shaping reward per metre of progress towards the goal [1/m].
        progress: the distance the progress is measured in: ``geodesic`` (default, the
            shortest collision-free route on the grid) or ``euclidean`` (straight line).
        alpha: learning rate α.
        gamma: discount γ.
        epsilon: ε in the first episode.
        epsilon_min: the floor of ε.
        epsilon_decay: ε's factor per episode.
        episodes: training episodes.
        max_steps: steps per episode at most.
    """

    robot_radius: float = 0.15
    step_length: float = 0.20
    turn_angle: float = math.pi / 4
    turn_step: float = 0.10
    lidar_fov: float = math.radians(240.0)
    lidar_beams: int = 25
    sectors: int = 5
    distance_edges: tuple[float, ...] = (0.35, 0.7)
    bearing_bins: int = 8
    goal_distance_edges: tuple[float, ...] = ()
    goal_radius: float = 0.25
    goal_reward: float = 100.0
    collision_reward: float = -100.0
    step_reward: float = -0.1
    progress_gain: float = 2.0
    progress: str = "geodesic"
    alpha: float = 0.2
    gamma: float = 0.98
    epsilon: float = 1.0
    epsilon_min: float = 0.02
    epsilon_decay: float = 0.98
    episodes: int = 300
    max_steps: int = 400

    def __post_init__(self) -> None:
        require_finite("robot_radius", self.robot_radius, lo=0.0, lo_open=True)
        require_finite("step_length", self.step_length, lo=0.0, lo_open=True)
        require_finite("turn_angle", self.turn_angle, lo=0.0, hi=math.pi, lo_open=True)
        require_finite("turn_step", self.turn_step, lo=0.0, hi=self.step_length)
        require_finite("lidar_fov", self.lidar_fov, lo=0.0, hi=2 * math.pi, lo_open=True)
        require_int("sectors", self.sectors, lo=1, hi=8)
        require_int("lidar_beams", self.lidar_beams, lo=2, hi=10_000)
        if self.lidar_beams % self.sectors:
            raise InputError(
                f"must be a multiple of sectors ({self.sectors}), got {self.lidar_beams}",
                param="lidar_beams",
            )
        object.__setattr__(self, "distance_edges", _edges("distance_edges", self.distance_edges))
        object.__setattr__(
            self, "goal_distance_edges", _edges("goal_distance_edges", self.goal_distance_edges)
        )
        if not self.distance_edges:
            raise InputError("needs at least one edge", param="distance_edges")
        require_int("bearing_bins", self.bearing_bins, lo=1, hi=64)
        require_finite("goal_radius", self.goal_radius, lo=0.0, lo_open=True)
        require_choice("progress", self.progress, PROGRESS_KINDS)
        for name in ("goal_reward", "collision_reward", "step_reward", "progress_gain"):
            require_finite(name, getattr(self, name))
        require_finite("alpha", self.alpha, lo=0.0, hi=1.0, lo_open=True)
        require_finite("gamma", self.gamma, lo=0.0, hi=1.0)
        require_finite("epsilon", self.epsilon, lo=0.0, hi=1.0)
        require_finite("epsilon_min", self.epsilon_min, lo=0.0, hi=1.0)
        require_finite("epsilon_decay", self.epsilon_decay, lo=0.0, hi=1.0)
        require_int("episodes", self.episodes, lo=1, hi=1_000_000)
        require_int("max_steps", self.max_steps, lo=1, hi=1_000_000)
        if self.n_states > 5_000_000:
            raise InputError(f"{self.n_states} states is too many (max 5000000)", param="sectors")

    @property
    def n_states(self) -> int:
        """Number of discrete states."""
        nd = len(self.distance_edges) + 1
        return nd**self.sectors * self.bearing_bins * (len(self.goal_distance_edges) + 1)

    def lidar(self) -> LidarModel:
        """The exact, coarse lidar of the state."""
        step = self.lidar_fov / (self.lidar_beams - 1)
        return LidarModel(fov=self.lidar_fov, angle_step=step * (1 - 1e-12), noise="none")


class DiscCollider:
    """Whether a disc of a given radius touches an occupied cell (module docstring).

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        radius: disc radius [m].
    """

    def __init__(self, grid, radius: float):
        self.grid = grid
        self.radius = require_finite("robot_radius", radius, lo=0.0, lo_open=True)
        self._mask = occupied_mask(grid)
        res = grid.resolution
        # distance [m] from each cell centre to the nearest occupied cell centre
        self._edt = distance_transform_edt(~self._mask) * res if self._mask.any() else None
        self._slack = math.sqrt(2.0) * res
        self._win = math.ceil(self.radius / res) + 1

    def clearance(self, xy) -> float:
        """Distance [m] from ``xy`` to the nearest occupied square (inf in an empty map; 0
        inside one); only exact where it is ≤ radius + √2 · res, else a lower bound."""
        g = self.grid
        x, y = float(xy[0]), float(xy[1])
        ox, oy = g.origin[0], g.origin[1]
        res = g.resolution
        ix, iy = math.floor((x - ox) / res), math.floor((y - oy) / res)
        if self._edt is None:
            return math.inf
        if 0 <= ix < g.width and 0 <= iy < g.height:
            bound = self._edt[iy, ix] - self._slack
            if bound > self.radius:
                return float(bound)
        w = self._win
        i0, i1 = max(0, ix - w), min(g.width, ix + w + 1)
        j0, j1 = max(0, iy - w), min(g.height, iy + w + 1)
        if i0 >= i1 or j0 >= j1:
            return math.inf
        jj, ii = np.nonzero(self._mask[j0:j1, i0:i1])
        if ii.size == 0:
            return math.inf
        x0 = ox + (ii + i0) * res
        y0 = oy + (jj + j0) * res
        dx = np.maximum(np.maximum(x0 - x, x - (x0 + res)), 0.0)
        dy = np.maximum(np.maximum(y0 - y, y - (y0 + res)), 0.0)
        return float(np.sqrt(dx * dx + dy * dy).min())

    def collides(self, xy) -> bool:
        """Clearance ≤ radius, or the centre outside the map."""
        g = self.grid
        u = (float(xy[0]) - g.origin[0]) / g.resolution
        v = (float(xy[1]) - g.origin[1]) / g.resolution
        if not (0.0 <= u < g.width and 0.0 <= v < g.height):
            return True
        return self.clearance(xy) <= self.radius


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def geodesic_field(grid, goal, radius: float) -> np.ndarray:
    """Shortest-route distance [m] from every cell to the goal, (H, W) rows y-up.

    Dijkstra (8-connected, steps res and √2 · res) over the cells whose centre is more
    than ``radius`` from every occupied cell centre (the disc fits there), from the cell
    holding ``goal``; every other cell takes its nearest such cell's value plus the
    distance to it. Cells cut off from the goal take the largest finite value.

    Args:
        grid: an :class:`~airis.core.occupancy_grid.OccupancyGrid`.
        goal: goal position (x, y) [m].
        radius: robot disc radius [m].
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    res = grid.resolution
    occ = occupied_mask(grid)
    clear = distance_transform_edt(~occ) * res if occ.any() else np.full(occ.shape, np.inf)
    ok = clear > radius
    if not ok.any():
        raise InputError("the robot fits nowhere in the maze", param="robot_radius")
    h, w = ok.shape
    idx = np.arange(h * w).reshape(h, w)
    ys, xs = np.nonzero(ok)
    rows, cols, vals = [], [], []
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        ny, nx = ys + dy, xs + dx
        keep = (ny < h) & (nx >= 0) & (nx < w)
        keep[keep] = ok[ny[keep], nx[keep]]
        rows.append(idx[ys[keep], xs[keep]])
        cols.append(idx[ny[keep], nx[keep]])
        vals.append(np.full(int(keep.sum()), res * math.hypot(dx, dy)))
    r, c, v = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    graph = coo_matrix((v, (r, c)), shape=(h * w, h * w)).tocsr()
    gx = min(max(math.floor((goal[0] - grid.origin[0]) / res), 0), w - 1)
    gy = min(max(math.floor((goal[1] - grid.origin[1]) / res), 0), h - 1)
    if not ok[gy, gx]:  # the nearest cell where the disc fits
        _, (iy, ix) = distance_transform_edt(~ok, return_indices=True)
        gy, gx = int(iy[gy, gx]), int(ix[gy, gx])
    dist = dijkstra(graph, directed=False, indices=int(idx[gy, gx])).reshape(h, w)
    finite = np.isfinite(dist)
    dist[~finite] = dist[finite].max()
    dist[~ok] = np.inf
    gap, (iy, ix) = distance_transform_edt(~ok, return_indices=True)
    return np.where(ok, dist, dist[iy, ix] + gap * res)


def discretise(ranges: np.ndarray, pose, goal, params: QParams) -> int:
    """The state index of a scan at ``pose`` (x, y, yaw) for ``goal`` (x, y) (module
    docstring: sectors right to left, then bearing, then goal distance)."""
    edges = params.distance_edges
    nd = len(edges) + 1
    r = np.asarray(ranges, float).reshape(params.sectors, -1).min(axis=1)
    digits = np.searchsorted(edges, r, side="right")  # inf -> the farthest bin
    s = 0
    for d in digits:
        s = s * nd + int(d)
    dx, dy = goal[0] - pose[0], goal[1] - pose[1]
    beta = _wrap(math.atan2(dy, dx) - pose[2])
    nb = params.bearing_bins
    b = math.floor((beta + math.pi / nb) / (2.0 * math.pi / nb)) % nb
    s = s * nb + b
    if params.goal_distance_edges:
        dist = math.hypot(dx, dy)
        g = int(np.searchsorted(params.goal_distance_edges, dist, side="right"))
        s = s * (len(params.goal_distance_edges) + 1) + g
    return s


def q_update(
    q: np.ndarray, s: int, a: int, r: float, s_next: int, terminal: bool, alpha: float, gamma: float
) -> float:
    """One Watkins Q-learning update in place; returns the TD error.

    Q(s, a) ← Q(s, a) + α [r + γ max_a' Q(s', a') − Q(s, a)], without the max term when
    the transition is terminal.
    """
    target = r if terminal else r + gamma * float(q[s_next].max())
    td = target - float(q[s, a])
    q[s, a] += alpha * td
    return td


class _Env:
    """The maze as a deterministic environment."""

    def __init__(self, maze, params: QParams):
        self.maze = maze
        self.p = params
        self.model = params.lidar()
        self.collider = DiscCollider(maze.grid, params.robot_radius)
        if self.collider.collides(maze.start[:2]):
            raise InputError("start collides with a wall", param="maze.start")
        self.field = None
        if params.progress == "geodesic":
            self.field = geodesic_field(maze.grid, maze.goal, params.robot_radius)

    def goal_distance(self, x: float, y: float) -> float:
        """Distance to the goal [m] the progress reward is measured in."""
        g = self.maze.goal
        if self.field is None:
            return math.hypot(g[0] - x, g[1] - y)
        grid = self.maze.grid
        ix = min(max(math.floor((x - grid.origin[0]) / grid.resolution), 0), grid.width - 1)
        iy = min(max(math.floor((y - grid.origin[1]) / grid.resolution), 0), grid.height - 1)
        return float(self.field[iy, ix])

    def state(self, pose) -> int:
        scan = cast(self.maze.grid, pose, self.model)
        return discretise(scan.ranges, pose, self.maze.goal, self.p)

    def step(self, pose, a: int):
        """(new pose, reward, terminal, reached, collided)."""
        p, g = self.p, self.maze.goal
        x, y, yaw = pose
        d0 = self.goal_distance(x, y)
        if a == 0:
            nyaw, ds = yaw, p.step_length
        else:
            nyaw = _wrap(yaw + (p.turn_angle if a == 1 else -p.turn_angle))
            ds = p.turn_step
        nx, ny = x + ds * math.cos(nyaw), y + ds * math.sin(nyaw)
        if ds > 0.0 and self.collider.collides((nx, ny)):
            return pose, p.collision_reward, True, False, True
        if math.hypot(g[0] - nx, g[1] - ny) <= p.goal_radius:
            return (nx, ny, nyaw), p.goal_reward, True, True, False
        d1 = self.goal_distance(nx, ny)
        return (nx, ny, nyaw), p.step_reward + p.progress_gain * (d0 - d1), False, False, False


def _argmax(row: np.ndarray, rng: np.random.Generator | None) -> int:
    best = np.flatnonzero(row == row.max())
    if best.size == 1 or rng is None:
        return int(best[0])
    return int(best[rng.integers(best.size)])


class Rollout(NamedTuple):
    """A greedy run: ``path`` (K, 3) poses [m, m, rad], ``reached``, ``collided``."""

    path: np.ndarray
    reached: bool
    collided: bool


def greedy_rollout(maze, q_table: np.ndarray, params: QParams) -> Rollout:
    """Follow the greedy policy (ties: the lowest action) from the start for at most
    ``max_steps`` steps."""
    env = _Env(maze, params)
    pose = tuple(float(v) for v in maze.start)
    path = [pose]
    for _ in range(params.max_steps):
        a = _argmax(q_table[env.state(pose)], None)
        pose, _, terminal, reached, collided = env.step(pose, a)
        if not collided:
            path.append(pose)
        if terminal:
            return Rollout(np.array(path), reached, collided)
    return Rollout(np.array(path), False, False)


class Training(NamedTuple):
    """What :func:`train` returns.

    Attributes:
        q_table: the learnt table (n_states, 3).
        episode_returns: (episodes,) undiscounted return of each episode.
        episode_successes: (episodes,) bool, the episode reached the goal.
        final_path: (K, 3) greedy-policy poses after training [m, m, rad].
        final_reached: the greedy policy reaches the goal.
        final_collided: the greedy policy collides.
    """

    q_table: np.ndarray
    episode_returns: np.ndarray
    episode_successes: np.ndarray
    final_path: np.ndarray
    final_reached: bool
    final_collided: bool


def train(maze, params: QParams, seed: int, q_init: np.ndarray | None = None) -> Training:
    """Q-learning on one maze (module docstring).

    Args:
        maze: a :class:`~airis.service_robot.mazes.Maze`.
        params: the :class:`QParams`.
        seed: rng seed (exploration and tie-breaking).
        q_init: a table to start from (copied; transfer), zeros when None.

    Returns:
        The :class:`Training`.
    """
    require_seed(seed)
    shape = (params.n_states, len(ACTIONS))
    if q_init is None:
        q = np.zeros(shape)
    else:
        q = np.array(q_init, float)
        if q.shape != shape:
            raise InputError(f"must have shape {shape}, got {q.shape}", param="q_init")
    rng = np.random.default_rng(seed)
    env = _Env(maze, params)
    returns = np.zeros(params.episodes)
    successes = np.zeros(params.episodes, bool)
    start = tuple(float(v) for v in maze.start)
    for k in range(params.episodes):
        eps = max(params.epsilon_min, params.epsilon * params.epsilon_decay**k)
        pose = start
        s = env.state(pose)
        total = 0.0
        for _ in range(params.max_steps):
            if rng.random() < eps:
                a = int(rng.integers(len(ACTIONS)))
            else:
                a = _argmax(q[s], rng)
            pose, r, terminal, reached, _ = env.step(pose, a)
            s_next = s if terminal else env.state(pose)
            q_update(q, s, a, r, s_next, terminal, params.alpha, params.gamma)
            total += r
            s = s_next
            if terminal:
                successes[k] = reached
                break
        returns[k] = total
    roll = greedy_rollout(maze, q, params)
    log.info(
        "%s: %d episodes, %d successes, greedy %s",
        maze.name,
        params.episodes,
        int(successes.sum()),
        "reaches the goal" if roll.reached else "fails",
    )
    return Training(q, returns, successes, roll.path, roll.reached, roll.collided)


def episodes_to_rate(successes: np.ndarray, rate: float, window: int = 20) -> int | None:
    """The number of episodes after which the success rate over the last ``window``
    episodes first reaches ``rate``; None if never."""
    require_finite("rate", rate, lo=0.0, hi=1.0)
    require_int("window", window, lo=1)
    x = np.asarray(successes, float)
    if x.size < window:
        return None
    mean = np.convolve(x, np.ones(window) / window, mode="valid")
    hit = np.flatnonzero(mean >= rate - 1e-12)
    return int(hit[0]) + window if hit.size else None


class Curriculum(NamedTuple):
    """What :func:`run_curriculum` returns: trainings keyed ``maze1``, ``maze2``,
    ``maze3`` (with transfer from the previous maze) and ``maze2_scratch``,
    ``maze3_scratch`` (from zeros)."""

    transfer: dict[str, Training]
    scratch: dict[str, Training]


def run_curriculum(seed: int, params: QParams | None = None) -> Curriculum:
    """Fig. 12: maze 1 from scratch, then mazes 2 and 3 each from the previous maze's
    table; mazes 2 and 3 also from scratch for comparison (same seed each)."""
    from airis.service_robot.mazes import curriculum

    params = params or QParams()
    mazes = curriculum()
    transfer: dict[str, Training] = {}
    scratch: dict[str, Training] = {}
    q = None
    for m in mazes:
        t = train(m, params, seed, q_init=q)
        transfer[m.name] = t
        q = t.q_table
    for m in mazes[1:]:
        scratch[m.name] = train(m, params, seed)
    return Curriculum(transfer, scratch)


@dataclass(frozen=True)
class CurriculumJob:
    """One seeded Fig. 12 run (picklable, for an executor's ``map``).

    Attributes:
        seed: the rng seed.
        params: the :class:`QParams`.
        window: the moving-average window of the success-rate curves [episodes].
        rate: the success rate :func:`episodes_to_rate` is measured at.
    """

    seed: int
    params: QParams = QParams()
    window: int = 20
    rate: float = 0.3

    def __post_init__(self) -> None:
        require_seed(self.seed)
        require_int("window", self.window, lo=1)
        require_finite("rate", self.rate, lo=0.0, hi=1.0)


class MazeCurves(NamedTuple):
    """One maze's learning curves, with and without transfer (JSON-ready lists).

    ``maze1`` has no previous maze: its transfer and scratch runs are the same run.

    Attributes:
        maze: the maze's name.
        transfer_success_rate: (episodes,) moving-average (``window``, over the episodes so
            far at the start) success rate, starting from the previous maze's table.
        scratch_success_rate: the same, starting from zeros.
        transfer_return: (episodes,) each episode's undiscounted return, with transfer.
        scratch_return: the same, from scratch.
        transfer_episodes_to_rate: :func:`episodes_to_rate` with transfer (None: never).
        scratch_episodes_to_rate: the same from scratch.
        transfer_greedy_reached: the greedy policy after training reaches the goal.
        scratch_greedy_reached: the same from scratch.
    """

    maze: str
    transfer_success_rate: list[float]
    scratch_success_rate: list[float]
    transfer_return: list[float]
    scratch_return: list[float]
    transfer_episodes_to_rate: int | None
    scratch_episodes_to_rate: int | None
    transfer_greedy_reached: bool
    scratch_greedy_reached: bool


class Fig12Curves(NamedTuple):
    """What :func:`fig12_curves` returns: ``seed``, ``window``, ``rate`` and one
    :class:`MazeCurves` per maze, simplest first."""

    seed: int
    window: int
    rate: float
    mazes: list[MazeCurves]


def _running_rate(successes: np.ndarray, window: int) -> list[float]:
    x = np.asarray(successes, float)
    c = np.concatenate([[0.0], np.cumsum(x)])
    k = np.arange(1, x.size + 1)
    lo = np.maximum(k - window, 0)
    return ((c[k] - c[lo]) / (k - lo)).tolist()


def curriculum_job(job: CurriculumJob) -> Fig12Curves:
    """Fig. 12's curves for one :class:`CurriculumJob` (top level: picklable)."""
    c = run_curriculum(job.seed, job.params)
    out = []
    for name, tr in c.transfer.items():
        sc = c.scratch.get(name, tr)
        out.append(
            MazeCurves(
                name,
                _running_rate(tr.episode_successes, job.window),
                _running_rate(sc.episode_successes, job.window),
                tr.episode_returns.tolist(),
                sc.episode_returns.tolist(),
                episodes_to_rate(tr.episode_successes, job.rate, job.window),
                episodes_to_rate(sc.episode_successes, job.rate, job.window),
                bool(tr.final_reached),
                bool(sc.final_reached),
            )
        )
    return Fig12Curves(job.seed, job.window, float(job.rate), out)


def fig12_curves(
    seed: int, params: QParams | None = None, *, window: int = 20, rate: float = 0.3
) -> Fig12Curves:
    """Fig. 12 recomputed: per maze, success-rate and return curves with and without
    transfer (:func:`run_curriculum`; five trainings, about 10 s with the defaults on one
    core).

    Args:
        seed: the rng seed.
        params: the :class:`QParams` (defaults when None).
        window: moving-average window of the success rate [episodes].
        rate: the success rate the episodes-to-rate figures are measured at.
    """
    return curriculum_job(CurriculumJob(seed, params or QParams(), window, rate))
