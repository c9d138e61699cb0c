"""mosaik's frames on a stream socket, cut from the bytes as they arrive: each a 4-byte big-endian
length and that many bytes of JSON (mosaik_api_v3.connection). Both ends of a connection use it
in an asyncio Protocol, so a frame is handled in the callback that completes it, without the
task wake-ups of a StreamReader (on these machines a third of a round trip)."""

from __future__ import annotations

import json
from typing import Any

MAX_FRAME_BYTES = 256 << 20  # a request or an answer: far above a site's largest (its init, some kB)


class Frames:
    """The frames of one direction of a connection, bounded by `most` bytes each (a serve's
    requests: ENCDYN_MAX_SERVE_REQUEST_BYTES)."""

    def __init__(self, what: str, most: int = MAX_FRAME_BYTES) -> None:
        self.what = what  # "a request", "an answer": for the message about a frame too long
        self.most = most
        self._buffer = bytearray()

    def clear(self) -> None:
        self._buffer = bytearray()

    def feed(self, data: bytes) -> list[Any]:
        """The messages that `data` completes, in order; ValueError for one too long, too deep or
        not JSON."""
        buf = self._buffer
        buf += data
        out = []
        while len(buf) >= 4:
            size = int.from_bytes(buf[:4], "big")
            if size > self.most:
                raise ValueError(f"{self.what} of {size} bytes (at most {self.most})")
            if len(buf) < 4 + size:
                break
            try:
                out.append(json.loads(buf[4:4 + size]))
            except RecursionError:  # JSON nested deeper than Python parses
                raise ValueError(f"{self.what} nested too deeply to read") from None
            del buf[:4 + size]
        return out
