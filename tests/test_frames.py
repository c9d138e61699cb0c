"""mosaik's frames cut from a TCP stream as it arrives (encdyn.distributed.frames), a
serve's session answering them in order, with its reading paused while its answers wait, and a
ciphertext's wire text (encdyn.distributed.wire)."""

from __future__ import annotations

import asyncio
import base64
import json
from array import array

import mosaik_api_v3
import pytest

from encdyn.distributed import wire
from encdyn.distributed.frames import MAX_FRAME_BYTES, Frames
from encdyn.distributed.serve import _Serving, _Session


def framed(value: object) -> bytes:
    body = json.dumps(value).encode()
    return len(body).to_bytes(4, "big") + body


MESSAGES = [[0, 0, ["step", [0, {"a": {"x": {"s.a": "AAAA"}}}, 9], {}]], [0, 1, ["get_data", [{}], {}]],
            [0, 2, ["finish", [1.5], {}]]]


def test_frames_are_the_same_however_the_stream_is_cut():
    stream = b"".join(framed(m) for m in MESSAGES)
    whole = Frames("a request").feed(stream)
    byte_by_byte = Frames("a request")
    singles = [m for i in range(len(stream)) for m in byte_by_byte.feed(stream[i:i + 1])]
    halves = Frames("a request")
    cut = len(framed(MESSAGES[0])) + 3  # inside the second frame's length
    split = halves.feed(stream[:cut]) + halves.feed(stream[cut:])
    assert whole == singles == split == MESSAGES


def test_a_frame_longer_than_the_bound_is_refused_from_its_length_alone():
    with pytest.raises(ValueError, match=f"an answer of {MAX_FRAME_BYTES + 1} bytes"):
        Frames("an answer").feed((MAX_FRAME_BYTES + 1).to_bytes(4, "big"))


class FakeTransport:
    def __init__(self) -> None:
        self.written: list[bytes] = []
        self.reading, self.closed = True, False

    def get_extra_info(self, name: str) -> tuple[str, int]:
        return ("127.0.0.1", 5)

    def write(self, data: bytes) -> None:
        self.written.append(data)

    def pause_reading(self) -> None:
        self.reading = False

    def resume_reading(self) -> None:
        self.reading = True

    def close(self) -> None:
        self.closed = True


class Echo(mosaik_api_v3.Simulator):
    def __init__(self, log: object) -> None:
        super().__init__({"models": {}, "extra_methods": ["echo"]})
        self.finalized = False

    def echo(self, value: int) -> int:
        return value

    def finalize(self) -> None:
        self.finalized = True


def test_a_session_answers_each_request_in_turn_and_pauses_while_its_answers_wait():
    async def session() -> tuple[_Session, FakeTransport, list[str]]:
        said: list[str] = []
        s = _Session(_Serving(Echo, said.append, once=False), "127.0.0.1:5")
        t = FakeTransport()
        s.connection_made(t)  # type: ignore[arg-type]
        stream = b"".join(framed([0, i, ["echo", [10 * i], {}]]) for i in range(3))
        stream += framed([0, 3, ["stop", [], {}]])
        s.data_received(stream[:7])
        s.data_received(stream[7:])
        s.pause_writing()
        paused = t.reading
        s.resume_writing()
        s.connection_lost(None)
        return s, t, [str(paused), *said]

    s, t, said = asyncio.run(session())
    assert [json.loads(w[4:]) for w in t.written] == [[1, 0, 0], [1, 1, 10], [1, 2, 20]]
    assert t.closed and s.sim.finalized and t.reading  # "stop" closed it; reading resumed
    assert said[0] == "False"  # reading stopped while the answers could not be written
    assert said[1:] == ["connection from 127.0.0.1:5", "connection from 127.0.0.1:5 closed"]


def test_a_ciphertexts_wire_text_is_its_limbs_little_endian_whatever_the_host():
    # limbs 1, -2 and 2^31 - 1 as fmi2Integer; the text a big-endian host sends must be the same
    limbs = array("i", [1, -2, 2**31 - 1])
    little = b"\x01\x00\x00\x00" + b"\xfe\xff\xff\xff" + b"\xff\xff\xff\x7f"
    native = limbs.tobytes()
    assert wire.limbs_of(wire.text_of(memoryview(native)), 3, "c") == native
    assert base64.b64decode(wire.text_of(native)) == little  # on this (little-endian) host
    swapped = wire._swapped(memoryview(little))  # what a big-endian host holds in its limbs
    assert swapped == b"\x00\x00\x00\x01" + b"\xff\xff\xff\xfe" + b"\x7f\xff\xff\xff"
    assert wire._swapped(swapped) == little
