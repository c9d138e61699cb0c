"""The parts of mosaik that are not its documented scenario API and that the mosaik engine
relies on (docs/decisions.md, "mosaik internals the engine keeps"): each test fails, naming
the internal, when the pinned mosaik or mosaik-api-v3 changes it."""

from __future__ import annotations

import inspect
import json

import mosaik
import mosaik_api_v3
from mosaik.async_scenario import AsyncWorld
from mosaik.proxies import BaseProxy, extract_version
from mosaik.starters import Starter
from mosaik_api_v3.connection import FAILURE, REQUEST, SUCCESS, encode

from encdyn.distributed.links import LinkStarter, _TimedProxy


def test_the_pinned_versions_are_the_ones_these_checks_were_written_for():
    from importlib.metadata import version

    assert (version("mosaik"), version("mosaik-api-v3")) == ("3.6.0", "3.0.16"), (
        "mosaik changed: review the internals below and docs/decisions.md before bumping the pins")
    assert mosaik and mosaik_api_v3


def test_mosaik_api_v3_frames_are_a_length_and_json_with_request_success_failure():
    # the serve and the run speak mosaik's frames themselves (orchestrator/distributed/frames.py)
    assert (REQUEST, SUCCESS, FAILURE) == (0, 1, 2), "mosaik_api_v3.connection message kinds changed"
    message = [REQUEST, 7, ["step", [0, {}, 1], {}]]
    framed = encode(message)
    what = "mosaik_api_v3.connection.encode"
    assert framed[:4] == len(framed[4:]).to_bytes(4, "big"), f"{what}: no 4-byte big-endian length"
    assert json.loads(framed[4:]) == message, f"{what}: not the message as JSON"


def test_a_proxy_of_our_own_implements_every_abstract_member_of_mosaiks_base_proxy():
    missing = sorted(getattr(_TimedProxy, "__abstractmethods__", set()))
    assert not missing, f"mosaik.proxies.BaseProxy has new abstract members: {missing}"
    for name in ("init", "send", "stop", "meta"):
        assert hasattr(BaseProxy, name), f"mosaik.proxies.BaseProxy no longer has '{name}'"


def test_extract_version_reads_the_api_version_of_an_init_answer():
    assert extract_version({"api_version": "3.0"}) == [3, 0], "mosaik.proxies.extract_version changed"


def test_a_world_starts_a_simulator_from_a_starter_object_of_our_own():
    missing = sorted(getattr(LinkStarter, "__abstractmethods__", set()))
    assert not missing, f"mosaik.starters.Starter has new abstract members: {missing}"
    assert list(inspect.signature(Starter.start).parameters) == ["self", "sim_id", "mosaik_remote",
                                                                 "mosaik_config"], "Starter.start changed"
    params = list(inspect.signature(AsyncWorld.start).parameters)
    assert params[:3] == ["self", "starter", "sim_id"], f"AsyncWorld.start(starter, sim_id) changed: {params}"
