"""Three mazes of increasing complexity for the Q-learning navigation of paper 03
(Ribeiro et al., CHARMIE, Sec. 2.2.3, the paragraph before Fig. 12 and Fig. 12 itself).

The paper shows (Fig. 12, an image taken from its ref. [54]) a differential robot that
learns three mazes "of iterative complexity": the first by trial and error alone, the next
two starting from what it learnt in the previous one. The mazes' dimensions are not
published: these are **our reconstructions**, fixed and seed-free (every wall below is in
metres, a multiple of the 0.05 m cell), drawn with
:func:`airis.core.occupancy_grid.grid_from_rectangles`. ERRATA 03 lists nothing about them.

* ``maze1`` (4 × 4 m): one inner wall; the start sees the goal's bearing blocked and must
  go round the wall's open end.
* ``maze2`` (6 × 6 m): two staggered walls, an S-shaped route (gap right, then gap left).
* ``maze3`` (8 × 8 m): three staggered walls, a double S (right, left, right).

Outer walls are 0.10 m thick inside the map's edge; inner walls 0.10 m thick; every gap is
1.7 m wide (between a wall's end and the outer wall). The start faces +x (yaw 0); the goal
is a point, reached within the learner's goal radius. The straight line from start to goal
crosses a wall in every maze.

Example:
    >>> m = maze("maze2")
    >>> m.grid.shape, m.grid.resolution, m.start, m.goal
    ((120, 120), 0.05, (0.6, 0.6, 0.0), (0.8, 5.4))
    >>> [k.name for k in curriculum()]
    ['maze1', 'maze2', 'maze3']
"""

from __future__ import annotations

from dataclasses import dataclass

from airis.core.checks import require_choice
from airis.core.occupancy_grid import OccupancyGrid, grid_from_rectangles

__all__ = ["MAZE_NAMES", "RESOLUTION", "Maze", "curriculum", "maze"]

#: cell size of every maze [m/cell]
RESOLUTION = 0.05
#: outer wall thickness [m]
_OUTER = 0.10
#: inner wall thickness [m]
_WALL = 0.10


@dataclass(frozen=True)
class Maze:
    """A maze: its grid, where the robot starts and where it must go.

    Attributes:
        name: ``maze1``, ``maze2`` or ``maze3``.
        grid: the occupancy grid (0 free, 100 occupied), origin (0, 0, 0).
        start: start pose (x, y, yaw) [m, m, rad].
        goal: goal position (x, y) [m].
    """

    name: str
    grid: OccupancyGrid
    start: tuple[float, float, float]
    goal: tuple[float, float]


def _border(size: float) -> list[tuple[float, float, float, float]]:
    t = _OUTER
    return [
        (0.0, 0.0, size, t),
        (0.0, size - t, size, size),
        (0.0, 0.0, t, size),
        (size - t, 0.0, size, size),
    ]


def _hwall(y: float, x0: float, x1: float) -> tuple[float, float, float, float]:
    """An inner horizontal wall centred on ``y`` from ``x0`` to ``x1`` [m]."""
    return (x0, y - _WALL / 2, x1, y + _WALL / 2)


# name -> (size [m], inner walls, start, goal)
_SPECS = {
    "maze1": (4.0, [_hwall(2.0, 0.0, 2.2)], (0.6, 0.6, 0.0), (1.0, 3.4)),
    "maze2": (
        6.0,
        [_hwall(2.0, 0.0, 4.2), _hwall(4.0, 1.8, 6.0)],
        (0.6, 0.6, 0.0),
        (0.8, 5.4),
    ),
    "maze3": (
        8.0,
        [_hwall(2.0, 0.0, 6.2), _hwall(4.0, 1.8, 8.0), _hwall(6.0, 0.0, 6.2)],
        (0.6, 0.6, 0.0),
        (7.4, 7.4),
    ),
}
#: the mazes, simplest first
MAZE_NAMES = tuple(_SPECS)


def maze(name: str) -> Maze:
    """One of the three mazes (module docstring).

    Args:
        name: ``maze1``, ``maze2`` or ``maze3``.

    Returns:
        The :class:`Maze`.

    Raises:
        InputError: an unknown name.
    """
    require_choice("maze", name, MAZE_NAMES)
    size, walls, start, goal = _SPECS[name]
    grid = grid_from_rectangles((size, size), RESOLUTION, _border(size) + walls)
    return Maze(name, grid, start, goal)


def curriculum() -> list[Maze]:
    """The three mazes in the order of Fig. 12 (simplest first)."""
    return [maze(n) for n in MAZE_NAMES]
