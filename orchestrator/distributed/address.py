"""Where a simulator listens: HOST:PORT over TCP, or unix:PATH, a Unix socket on this host.

A run's own simulators listen on Unix sockets in a directory only its user can enter: nobody
else on the host can drive them (a loopback TCP port is open to every local user), and a
request costs less (docs/distributed.md, "Cost": on these virtual machines a 100-byte send to a
process on the other CPU costs its sender 25-35 us on loopback TCP, 2 us on a Unix socket)."""

from __future__ import annotations

import asyncio
import ipaddress
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from orchestrator.errors import UserError

UNIX = "unix:"
MAX_SOCKET_PATH_BYTES = 107  # sun_path holds 108 bytes with the terminating NUL (Linux)

_P = TypeVar("_P", bound=asyncio.Protocol)


@dataclass(frozen=True)
class Address:
    host: str = ""
    port: int = 0
    path: str | None = None  # a Unix socket

    def __str__(self) -> str:
        return f"{UNIX}{self.path}" if self.path is not None else f"{self.host}:{self.port}"

    @property
    def here(self) -> bool:
        """The simulator shares this host's CPUs."""
        return self.path is not None or is_loopback(self.host)

    async def connect(self, protocol: Callable[[], _P]) -> tuple[asyncio.BaseTransport, _P]:
        loop = asyncio.get_running_loop()
        if self.path is not None:
            return await loop.create_unix_connection(protocol, self.path)
        return await loop.create_connection(protocol, self.host, self.port)

    async def streams(self) -> tuple[asyncio.StreamReader, asyncio.StreamWriter]:
        if self.path is not None:
            return await asyncio.open_unix_connection(self.path)
        return await asyncio.open_connection(self.host, self.port)

def parse_address(text: str, where: str) -> Address:
    if text.startswith(UNIX):
        path = text[len(UNIX):]
        if not path or "\0" in path or len(path.encode()) > MAX_SOCKET_PATH_BYTES:
            raise UserError(f"{where}: expected unix:PATH, a socket path of 1..{MAX_SOCKET_PATH_BYTES} "
                            f"bytes, got '{text}'")
        return Address(path=path)
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise UserError(f"{where}: expected HOST:PORT (a port 0..65535) or unix:PATH, got '{text}'")
    return Address(host, int(port))


def is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"
