"""The tour moves every solver shares: nearest-neighbour construction, the 2-opt + Or-opt
local search and the double-bridge kick of an iterated local search (paper 04's GA uses them
as its memetic step, paper 02's tour improves the Christofides cycle with them; the
nearest-neighbour + 2-opt family is the local search alone)."""

from __future__ import annotations

import numpy as np

from airis.core.tours.base import BIG, CycleProblem


def improve_cycle(D, t, nbr, queue, tol, or_opt=True):
    """First-improvement 2-opt + Or-opt on the cycle ``t`` (a list, changed in place).

    Scalar Python with neighbour lists and a queue of active nodes ("don't-look bits"):
    a node leaves the queue when none of its moves improves, and the end nodes of every
    changed edge re-enter it. Moves from node ``a`` (``nbr[a]`` sorted by distance, the
    scan stops once the new edge at ``a`` is no shorter than the one it replaces):

    * 2-opt in both tour directions (new edge (a, c), c a neighbour of a);
    * Or-opt: the segment of 1-3 nodes that starts at ``a`` (going forward or backward)
      is re-inserted next to a neighbour ``c`` of ``a``, on either side of ``c`` and in
      either orientation (a segment insertion with or without reversal, "or-2opt").

    Every move is applied as one to three 2-opt reversals, each of the shorter side, so
    a move costs O(min(k, m − k)) list operations.
    """
    m = len(t)
    pos = [0] * m
    for k, v in enumerate(t):
        pos[v] = k
    d = memoryview(D)
    inq = [False] * m
    q = []
    for v in queue:
        if not inq[v]:
            inq[v] = True
            q.append(v)

    def rev(i, j):  # reverse forward positions i..j (cyclic)
        L = (j - i) % m + 1
        if 2 * L > m:
            i, j = (j + 1) % m, (i - 1) % m
            L = m - L
        if i <= j:
            seg = t[i : j + 1]
            seg.reverse()
            t[i : j + 1] = seg
            for k in range(i, j + 1):
                pos[t[k]] = k
        else:
            for _ in range(L // 2):
                a, b = t[i], t[j]
                t[i], t[j] = b, a
                pos[b], pos[a] = i, j
                i = i + 1 if i + 1 < m else 0
                j = j - 1 if j > 0 else m - 1

    def make(x, y, z, w):  # path x y ... z w -> edges (x,z), (y,w)
        if t[(pos[x] + 1) % m] == y:
            rev(pos[y], pos[z])
        else:
            rev(pos[z], pos[y])

    def push(*vs):
        for v in vs:
            if not inq[v]:
                inq[v] = True
                q.append(v)

    qi = 0
    while qi < len(q):
        a = q[qi]
        qi += 1
        inq[a] = False
        if qi > 4096:
            del q[:qi]
            qi = 0
        improved = True
        while improved:
            improved = False
            pa = pos[a]
            na = nbr[a]
            # 2-opt, both directions
            for step in (1, -1):
                b = t[(pa + step) % m]
                dab = d[a, b]
                for c in na:
                    g1 = dab - d[a, c]
                    if g1 <= tol:
                        break
                    pc = pos[c]
                    e = t[(pc + step) % m]
                    if c == b or e == a:
                        continue
                    delta = g1 + d[c, e] - d[b, e]
                    if delta > tol:
                        if step == 1:
                            make(a, b, c, e)
                        else:
                            make(c, e, a, b)
                        push(a, b, c, e)
                        improved = True
                        break
                if improved:
                    break
            if improved or not or_opt:
                continue
            # Or-opt: segment s1=a .. sL (going `step`), moved next to a neighbour c of a
            for step in (1, -1):
                p = t[(pa - step) % m]
                sl = a
                for L in (1, 2, 3):
                    if L > 1:
                        sl = t[(pa + step * (L - 1)) % m]
                    nx = t[(pa + step * L) % m]
                    if nx == p or m < L + 3:
                        break
                    g = d[p, a] + d[sl, nx] - d[p, nx]
                    if g <= tol:
                        continue
                    for c in na:
                        g1 = g - d[c, a]
                        if g1 <= tol:
                            break
                        pc = pos[c]
                        if (pc - pa) * step % m < L:  # c inside the segment
                            continue
                        for e in (t[(pc + 1) % m], t[(pc - 1) % m]):
                            if (pos[e] - pa) * step % m < L:
                                continue
                            if g1 - d[sl, e] + d[c, e] > tol:
                                if step == 1:
                                    f, l, P, N = a, sl, p, nx
                                else:
                                    f, l, P, N = sl, a, nx, p
                                if t[(pos[c] + 1) % m] == e:
                                    u, v = c, e
                                else:
                                    u, v = e, c
                                if u == N or v == P:
                                    continue
                                make(P, f, u, v)
                                make(P, u, N, l)
                                if L > 1 and not (u == c) == (l == a):
                                    make(u, l, f, v)
                                push(p, nx, a, sl, c, e)
                                improved = True
                                break
                        if improved:
                            break
                    if improved:
                        break
                if improved:
                    break
    return t


def local_search(
    D: np.ndarray,
    cycle: np.ndarray,
    nbr: np.ndarray | list,
    or_opt: bool = True,
    active: np.ndarray | None = None,
) -> np.ndarray:
    """2-opt (+ Or-opt) local search on a cycle with neighbour lists (:func:`improve_cycle`).

    ``active`` (bool per node, default all) are the nodes queued first; the search then
    follows the changed edges only, so repairing a local perturbation is cheap.
    """
    t = [int(v) for v in cycle]
    m = len(t)
    if m < 4:
        return np.array(t, dtype=np.intp)
    tol = 1e-9 * max(float(np.abs(D[D > -BIG / 2]).max(initial=1.0)), 1.0)
    nb = nbr if isinstance(nbr, list) else nbr.tolist()
    queue = t if active is None else [int(v) for v in np.flatnonzero(active)]
    return np.array(improve_cycle(D, t, nb, queue, tol, or_opt), dtype=np.intp)


def nn_order(
    D: np.ndarray, first: int | None, p: np.ndarray | None = None, s: np.ndarray | None = None
) -> np.ndarray:
    """Nearest-neighbour order on the distances ``D`` from node ``first`` (None: the point
    of ``p`` nearest the start ``s``)."""
    n = len(D)
    if first is None:
        first = int(np.argmin(np.linalg.norm(p - s, axis=1)))
    order = np.empty(n, dtype=np.intp)
    free = np.ones(n, dtype=bool)
    cur = first
    for k in range(n):
        order[k] = cur
        free[cur] = False
        if k + 1 < n:
            row = np.where(free, D[cur], np.inf)
            cur = int(np.argmin(row))
    return order


def double_bridge(rng: np.random.Generator, order: np.ndarray, window: int = 50) -> np.ndarray:
    """Double-bridge kick (segments A B C D → A C B D) with its cuts within ``window``."""
    n = len(order)
    if n < 8:
        return rng.permutation(order)
    w = min(window, n - 1)
    lo = int(rng.integers(1, n - w + 1)) if n - w >= 1 else 1
    a, b, c = np.sort(rng.choice(np.arange(lo, min(lo + w, n)), size=3, replace=False))
    return np.concatenate([order[:a], order[b:c], order[a:b], order[c:]])


def changed_nodes(prob: CycleProblem, child: np.ndarray, parents: list[np.ndarray]) -> np.ndarray:
    """Nodes of the child's cycle with an edge that none of the parents' cycles has."""
    c = prob.to_cycle(child)
    succ = np.empty(prob.m, dtype=np.intp)
    succ[c] = np.roll(c, -1)
    new = np.ones(prob.m, dtype=bool)
    for par in parents:
        q = prob.to_cycle(par)
        s_q, p_q = np.empty_like(succ), np.empty_like(succ)
        s_q[q], p_q[q] = np.roll(q, -1), np.roll(q, 1)
        new &= (succ != s_q) & (succ != p_q)
    act = new.copy()
    act[succ[new]] = True
    return act


def iterated_local_search(
    prob: CycleProblem,
    order: np.ndarray,
    nbr: np.ndarray,
    kicks: int,
    rng: np.random.Generator,
) -> np.ndarray:
    """2-opt + Or-opt to a local optimum, then ``kicks`` times: a localized double bridge,
    repaired by the local search from the changed edges only, kept when not longer.

    Args:
        prob: the problem (its cycle form).
        order: (N,) initial visiting order.
        nbr: candidate neighbours per node (:meth:`CycleProblem.neighbours`).
        kicks: double-bridge steps (0: the local search alone).
        rng: the kicks' random generator.

    Returns:
        (N,) the best order found; never longer than ``order``.
    """

    def improve(o: np.ndarray, active: np.ndarray | None = None) -> np.ndarray:
        return prob.from_cycle(local_search(prob.D, prob.to_cycle(o), nbr, active=active))

    cur = improve(np.asarray(order, dtype=np.intp))
    cur_len = float(prob.lengths(cur[None])[0])
    for _ in range(kicks if len(cur) >= 8 else 0):
        kid = double_bridge(rng, cur)
        kid = improve(kid, changed_nodes(prob, kid, [cur]))
        k_len = float(prob.lengths(kid[None])[0])
        if k_len <= cur_len:
            cur, cur_len = kid, k_len
    return cur
