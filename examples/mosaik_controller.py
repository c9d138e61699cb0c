"""The teleoperation controller of examples/teleop_plain.json, eqs (8)-(9), as an ordinary mosaik
API-v3 simulator: written with mosaik_api_v3 alone, no EncDyn code. examples/mosaik_mixed.json
places it beside the EncDyn plants (docs/distributed.md, "Ordinary mosaik simulators").

    python examples/mosaik_controller.py [HOST:PORT]    (default 127.0.0.1:5678; port 0: any)

It prints `listening on HOST:PORT` once it accepts, serves one connection (one run), and exits.
"""

from __future__ import annotations

import asyncio
import sys
from typing import Any

import mosaik_api_v3
from mosaik_api_v3.connection import Channel

META = {
    "api_version": "3.0",
    "type": "time-based",
    "models": {
        "Controller": {
            "public": True,
            "params": ["mm", "ms", "mms", "mu_m", "mu_s", "kp", "kd", "cf", "seedSignDefect"],
            "attrs": ["xm", "vm", "am", "xs", "vs", "as", "tau_m", "tau_s"],
        },
    },
}


def sign(v: float) -> float:
    return float((v > 0.0) - (v < 0.0))


class Controller(mosaik_api_v3.Simulator):
    """PD coupling with inertia and friction compensation, evaluated once a step on the inputs
    the step brings (the same arithmetic, in the same order, as the FMU TeleopControllerPlain)."""

    def __init__(self) -> None:
        super().__init__(META)
        self.entities: dict[str, dict[str, Any]] = {}

    def init(self, sid: str, time_resolution: float = 1.0, **sim_params: Any) -> dict[str, Any]:
        return self.meta

    def create(self, num: int, model: str, **params: Any) -> list[dict[str, Any]]:
        out = []
        for i in range(num):
            eid = f"controller_{len(self.entities) + i}"
            self.entities[eid] = {"p": params, "tau_m": 0.0, "tau_s": 0.0}
            out.append({"eid": eid, "type": model})
        return out

    def step(self, time: int, inputs: dict[str, Any], max_advance: int) -> int:
        for eid, attrs in inputs.items():
            e, p = self.entities[eid], self.entities[eid]["p"]
            x = {name: next(iter(by_source.values())) for name, by_source in attrs.items()}
            e["tau_m"] = ((p["mm"] - p["mms"]) * x["am"] + p["kp"] * (x["xs"] - x["xm"])
                          + p["kd"] * (x["vs"] - x["vm"]) + p["cf"] * p["mu_m"] * sign(x["vm"]))
            e["tau_s"] = ((p["ms"] - p["mms"]) * x["as"] + p["kp"] * (x["xm"] - x["xs"])
                          + p["kd"] * (x["vm"] - x["vs"])
                          + p["cf"] * p["mu_s"] * sign(x["vm"] if p["seedSignDefect"] else x["vs"]))
        return time + 1

    def get_data(self, outputs: dict[str, list[str]]) -> dict[str, dict[str, Any]]:
        return {eid: {a: self.entities[eid][a] for a in attrs} for eid, attrs in outputs.items()}


async def main(address: str) -> None:
    host, _, port = address.rpartition(":")
    done = asyncio.get_running_loop().create_future()

    async def session(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            await mosaik_api_v3.run_simulator(Channel(reader, writer), Controller(), api_compliant=True)
        finally:
            if not done.done():
                done.set_result(None)

    server = await asyncio.start_server(session, host, int(port))
    print("listening on {}:{}".format(*server.sockets[0].getsockname()[:2]), flush=True)
    async with server:
        await done


if __name__ == "__main__":
    asyncio.run(main(sys.argv[1] if len(sys.argv) > 1 else "127.0.0.1:5678"))
