"""Which components share a simulator on the mosaik engine (docs/distributed.md, "Sites").

A component's "site" names the simulator it runs in: the components of one site are one mosaik
simulator, one process and one connection, and the connections between them stay inside it
(the local master's loop over those components). A component without a site is a site of its
own. Grouping changes no result: under Gauss-Seidel the sites step in the order of their first
member, each site's members in the graph's order, and that is refused unless every connection
keeps the kind it has in the graph's order (direct from earlier, from the previous step from
later); under Jacobi every connection carries the previous step's value anyway.
"""

from __future__ import annotations

from dataclasses import dataclass

from encdyn.errors import UserError
from encdyn.graph.model import Connection


@dataclass(frozen=True)
class Site:
    name: str
    members: tuple[str, ...]  # in the graph's order: the order they step in under Gauss-Seidel
    at: str | None  # the running `encdyn serve` that hosts it, or None: this run starts one
    named: bool  # declared by "site" (else: a lone component, named after it)

    def describe(self) -> str:
        if not self.named:
            return f"component '{self.members[0]}'"
        return f"site '{self.name}' (components {', '.join(repr(m) for m in self.members)})"


def sites_of(data: dict, order: list[str], connections: list[Connection], algorithm: str,
             where: str) -> list[Site]:
    """The sites of a graph (its JSON, its resolved order and connections), in stepping order.
    `where`: the graph's name, for the messages."""
    specs = data["components"]
    groups: dict[str, list[str]] = {}
    for name in order:
        groups.setdefault(_key(specs, name), []).append(name)
    out = []
    for key, members in groups.items():
        addresses = {specs[m].get("at") for m in members}
        if len(addresses) > 1:
            shown = ", ".join(f"'{m}' at {specs[m].get('at') or 'none'}" for m in members)
            raise UserError(f"{where}: $.components.{members[0]}.site: site '{key[1:]}' has components "
                            f"placed apart ({shown}); expected one 'at' for all of a site, or none: one "
                            "simulator runs them")
        if key[0] == "@" and key[1:] in specs and key[1:] not in members:
            raise UserError(f"{where}: $.components.{members[0]}.site: '{key[1:]}' is the name of a "
                            "component outside this site (expected a site name that names no other "
                            "component: a component without a site is a site of its own)")
        out.append(Site(key[1:] if key[0] == "@" else members[0], tuple(members), addresses.pop(),
                        key[0] == "@"))
    if algorithm == "gauss-seidel":
        _keep_connection_kinds(out, order, connections, where)
    return out


def _key(specs: dict, name: str) -> str:
    """A declared site and a component's own name never meet: '@site' and '#component'."""
    site = specs[name].get("site")
    return f"@{site}" if site is not None else f"#{name}"


def _keep_connection_kinds(sites: list[Site], order: list[str], connections: list[Connection],
                           where: str) -> None:
    stepped = [m for s in sites for m in s.members]
    for c in connections:
        before = order.index(c.src.comp) < order.index(c.dst.comp)
        if before != (stepped.index(c.src.comp) < stepped.index(c.dst.comp)):
            kind = "direct" if before else "from the previous step"
            raise UserError(
                f"{where}: $.experiment.order: under Gauss-Seidel the sites step one after another "
                f"({' | '.join(', '.join(s.members) for s in sites)}), which would change the connection "
                f"{c.src} -> {c.dst} ({kind} in the order {', '.join(order)}); expected an order in which "
                "each site's components follow one another as far as their connections see it")
