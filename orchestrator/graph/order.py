"""The order components step in: producers before consumers, cycles broken; and the
direct-feedthrough cycles (algebraic loops) Gauss-Seidel cannot order."""

from __future__ import annotations

import heapq

from encdyn.graph.model import Component, Connection, ScalarLink
from encdyn.modeldesc import feedthrough


def dependency_order(names: list[str], conns: list[Connection]) -> list[str]:
    """Producers before consumers. A cycle is broken at the remaining component with the fewest
    connections from components not yet placed (ties: declaration order), so in the
    teleoperation loop both plants (one input each) come before the controller (six).
    O((n + connections) log n): a heap of (waiting connections, declaration index), entries
    that went stale when a producer was placed are skipped as they come up."""
    index = {n: i for i, n in enumerate(names)}
    waiting = dict.fromkeys(names, 0)
    consumers: dict[str, list[str]] = {n: [] for n in names}
    for c in conns:
        if c.src.comp != c.dst.comp:
            waiting[c.dst.comp] += 1
            consumers[c.src.comp].append(c.dst.comp)
    heap = [(waiting[n], index[n], n) for n in names]
    heapq.heapify(heap)
    order: list[str] = []
    placed: set[str] = set()
    while heap:
        count, _, name = heapq.heappop(heap)
        if name in placed or count != waiting[name]:
            continue
        order.append(name)
        placed.add(name)
        for dst in consumers[name]:
            if dst not in placed:
                waiting[dst] -= 1
                heapq.heappush(heap, (waiting[dst], index[dst], dst))
    return order


def feedthrough_cycle(comps: dict[str, Component], conns: list[ScalarLink]) -> list[str] | None:
    """A cycle of variables through connections and direct feedthrough, named, or None."""
    edges: dict[str, set[str]] = {}
    for c in conns:
        edges.setdefault(str(c.src), set()).add(str(c.dst))
    for name, comp in comps.items():
        for out, ins in feedthrough(comp.md).items():
            for i in ins:
                edges.setdefault(f"{name}.{i}", set()).add(f"{name}.{out}")
    # depth first, without recursion: a chain of thousands of components is deeper than
    # Python's recursion limit
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    for root in sorted(edges):
        if root in state:
            continue
        path, pending = [root], [iter(sorted(edges[root]))]
        state[root] = 1
        while pending:
            nxt = next(pending[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                pending.pop()
            elif state.get(nxt) == 1:
                return [*path[path.index(nxt):], nxt]
            elif nxt not in state:
                state[nxt] = 1
                path.append(nxt)
                pending.append(iter(sorted(edges.get(nxt, ()))))
    return None
