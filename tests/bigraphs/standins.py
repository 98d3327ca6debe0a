"""Small hand-built tracking transition systems of the engine's shape, for the planning tests.

``intro()`` is the introductory example of paper 13 (Tables 1-4): vertex orders and residue
functions are those of Table 3 (residue pairs are ``(output vertex, input vertex)``).
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Transition:
    src: int
    dst: int
    rule: str
    agents: tuple[int, ...]
    objects: tuple[int, ...]
    duration: int
    label: str
    residue: dict = field(default_factory=dict)
    perm: tuple[int, ...] | None = None


@dataclass
class TTS:
    states: list
    transitions: list[Transition]
    objects: dict[int, str]
    agents: dict[int, str]
    vertices: list[list[int]] = field(default_factory=list)

    def object_vertices(self, state: int) -> list[int]:
        return self.vertices[state]


def intro() -> TTS:
    """Introductory example: s0 (A: U, U; B), s1 (A: U; B: U), s2 (A; B: U, U)."""
    # s0: 0 A, 1 U, 2 U, 3 B; s1: 0 A, 1 U, 2 B, 3 U; s2: 0 A, 1 B, 2 U, 3 U
    res = [
        {0: 0, 1: 2, 2: 3, 3: 1},  # f1: <s0, r1> -> s1, the agent at vertex 1 moves
        {0: 0, 1: 1, 2: 3, 3: 2},  # f2: <s0, r1> -> s1, the agent at vertex 2 moves
        {0: 0, 1: 3, 2: 1, 3: 2},  # f3: <s0, r2> -> s2
        {0: 0, 1: 2, 2: 3, 3: 1},  # f4: <s1, r1> -> s2
    ]
    trs = [
        Transition(0, 1, "r1", (1,), (1,), 2, "f1", res[0]),
        Transition(0, 1, "r1", (2,), (2,), 2, "f2", res[1]),
        Transition(0, 2, "r2", (1, 2), (1, 2), 1, "f3", res[2]),
        Transition(1, 2, "r1", (1,), (1,), 2, "f4", res[3]),
    ]
    return TTS(
        states=["s0", "s1", "s2"],
        transitions=trs,
        objects={1: "U", 2: "U"},
        agents={1: "U", 2: "U"},
        vertices=[[1, 2], [1, 3], [2, 3]],
    )


def from_functions(n_states: int, n_obj: int, specs: list[tuple]) -> TTS:
    """A TTS from ``(src, dst, perm, involved (0-based), duration[, agents])`` tuples."""
    trs = []
    for k, (src, dst, perm, involved, dur, *agents) in enumerate(specs):
        objs = tuple(sorted(i + 1 for i in involved))
        ags = tuple(sorted(i + 1 for i in agents[0])) if agents else objs
        trs.append(Transition(src, dst, f"r{k % 3}", ags, objs, dur, f"f{k + 1}", {},
                              tuple(perm)))  # fmt: skip
    return TTS(
        states=[f"s{k}" for k in range(n_states)],
        transitions=trs,
        objects={k + 1: "O" for k in range(n_obj)},
        agents={k + 1: "O" for k in range(n_obj)},
    )
