"""The order components step in: producers before consumers, cycles broken; and the
direct-feedthrough cycles (algebraic loops) Gauss-Seidel cannot order."""

from __future__ import annotations

from encdyn.graph.model import Component, Connection, ScalarLink
from encdyn.modeldesc import feedthrough


def dependency_order(names: list[str], conns: list[Connection]) -> list[str]:
    """Producers before consumers. A cycle is broken at the remaining component with the fewest
    connections from components not yet placed (ties: declaration order), so in the
    teleoperation loop both plants (one input each) come before the controller (six)."""
    order: list[str] = []
    while len(order) < len(names):
        placed = set(order)
        waiting = {n: sum(1 for c in conns if c.dst.comp == n and c.src.comp not in placed | {n})
                   for n in names if n not in placed}
        order.append(min(waiting, key=lambda n: (waiting[n], names.index(n))))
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
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt):], nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None
