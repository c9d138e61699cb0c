"""The model description of a model that lives only in a serve's FMU directory: the graph names
the model, the FMU never travels, but the master needs its variables to check the graph. It asks
the serve through the run's own connection (encdyn.distributed.links: its TLS, its
`experiment.call_timeout`, its faults), with an `init` that only describes."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from encdyn.errors import PeerError, UserError

if TYPE_CHECKING:
    from fmpy.model_description import ModelDescription

    from encdyn.distributed.links import Link


async def _ask(link: Link, model: str) -> Any:
    from encdyn.distributed.links import LinkStarter

    proxy = await LinkStarter(link).start(link.site.name, None, None)
    try:
        return await proxy.send(["init", ["describe"], {"time_resolution": 1.0, "describe": True,
                                                        "model": model}])
    finally:
        await proxy.stop()


def describe_served(address: str, model: str, where: str, experiment: dict[str, Any],
                    base: Path) -> ModelDescription:
    """The description of `model` at the serve at `address`; a serve that cannot be reached or
    breaks the protocol is a PeerError (exit 1), a model it does not have a UserError (exit 2)."""
    import uvloop
    from fmpy import read_model_description

    from encdyn.distributed.address import parse_address
    from encdyn.distributed.engine import DEFAULT_CALL_TIMEOUT_S
    from encdyn.distributed.links import Link, LinkFault
    from encdyn.distributed.placement import Site
    from encdyn.distributed.tls import graph_tls
    from encdyn.modeldesc import check_description

    at = parse_address(address, where)
    files = graph_tls(experiment, base) if at.tcp else None
    tls = files.context(server=False, where=f"{where}: experiment.tls") if files is not None else None
    timeout = float(experiment.get("call_timeout", DEFAULT_CALL_TIMEOUT_S))
    link = Link(Site(f"model '{model}'", (model,), address, False), at, timeout, 0.0, 0.0, [], tls=tls)
    try:
        meta = uvloop.run(_ask(link, model))
    except LinkFault as exc:
        f = exc.fault
        raise PeerError(f"{where}: cannot ask the encdyn serve at {address} for model '{model}': "
                        f"{f.function} {f.reason}") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("refused", meta.get("model_description")), str):
        raise PeerError(f"{where}: the encdyn serve at {address} answered no model description "
                        f"({str(meta)[:40]!r}; expected an encdyn serve there)")
    if "refused" in meta:
        try:
            reason = json.loads(meta["refused"])["reason"]
        except (ValueError, KeyError, TypeError):
            reason = str(meta["refused"])[:200]
        raise UserError(f"{where}: the encdyn serve at {address}: {reason}")
    check_description(meta["model_description"].encode("utf-8"),
                      f"{where}: the model description of '{model}' from {address}")
    with tempfile.TemporaryDirectory(prefix="encdyn-md-") as tmp:
        path = Path(tmp) / "modelDescription.xml"
        path.write_text(meta["model_description"], encoding="utf-8")
        try:
            return read_model_description(str(path))
        except Exception as exc:
            raise PeerError(f"{where}: the model description of '{model}' from {address} does not read: "
                            f"{exc}") from None
