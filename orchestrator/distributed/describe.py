"""The model description of a model that lives only in a serve's FMU directory: the graph names
the model, the FMU never travels, but the master needs its variables to check the graph. It asks
the serve over mosaik's own channel (an `init` that only describes)."""

from __future__ import annotations

import asyncio
import json
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from encdyn.errors import UserError

if TYPE_CHECKING:
    from fmpy.model_description import ModelDescription

    from encdyn.distributed.address import Address

_ASK_TIMEOUT_S = 30.0


async def _ask(at: Address, model: str) -> str:
    from mosaik_api_v3.connection import Channel

    reader, writer = await asyncio.wait_for(at.streams(), _ASK_TIMEOUT_S)
    channel = Channel(reader, writer)
    try:
        request = ["init", ["describe"], {"time_resolution": 1.0, "describe": True, "model": model}]
        meta = await asyncio.wait_for(channel.send(request), _ASK_TIMEOUT_S)
    finally:
        await channel.close()
    if "refused" in meta:
        raise ValueError(json.loads(meta["refused"])["reason"])
    return str(meta["model_description"])


def describe_served(address: str, model: str, where: str) -> ModelDescription:
    from fmpy import read_model_description
    from mosaik_api_v3.connection import RemoteException

    from encdyn.distributed.address import parse_address
    from encdyn.modeldesc import check_description

    try:
        xml = asyncio.run(_ask(parse_address(address, where), model))
    except (OSError, TimeoutError, asyncio.IncompleteReadError) as exc:
        why = "no answer" if isinstance(exc, TimeoutError) else (getattr(exc, "strerror", None) or str(exc))
        raise UserError(f"{where}: cannot ask the encdyn serve at {address} for model '{model}': {why} "
                        "(expected a running `encdyn serve --fmus DIR` there)") from None
    except (RemoteException, ValueError) as exc:
        reason = exc.remote_msg if isinstance(exc, RemoteException) else str(exc)
        raise UserError(f"{where}: the encdyn serve at {address}: {reason}") from None
    check_description(xml.encode("utf-8"), f"{where}: the model description of '{model}' from {address}")
    with tempfile.TemporaryDirectory(prefix="encdyn-md-") as tmp:
        path = Path(tmp) / "modelDescription.xml"
        path.write_text(xml, encoding="utf-8")
        try:
            return read_model_description(str(path))
        except Exception as exc:
            raise UserError(f"{where}: the model description of '{model}' from {address} does not read: "
                            f"{exc}") from None
