"""Where a simulator is reached: HOST:PORT over TCP, unix:PATH (a Unix socket on this host), or,
for a simulator the run starts itself, its end of a socket pair: no address at all, so nobody
else can connect to it (a loopback TCP port is open to every local user), no socket file is
left on any way out, and a request costs less to send (docs/distributed.md, "Cost": on these
virtual machines a 100-byte send to a process on the other CPU costs its sender 22-35 us on
loopback TCP, 2 us on a Unix socket). Imports nothing heavy: the graph loader checks addresses."""

from __future__ import annotations

import ipaddress
import socket
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

from encdyn.errors import UserError, quoted

if TYPE_CHECKING:
    import asyncio
    import ssl

UNIX = "unix:"
MAX_SOCKET_PATH_BYTES = 107  # sun_path holds 108 bytes with the terminating NUL (Linux)

_P = TypeVar("_P", bound="asyncio.Protocol")


@dataclass(frozen=True)
class Address:
    host: str = ""
    port: int = 0
    path: str | None = None  # a Unix socket
    pair: socket.socket | None = field(default=None, compare=False)  # the run's end of a socket pair
    pid: int = 0  # with a pair: the simulator's process

    def __str__(self) -> str:
        if self.pair is not None:
            return f"process {self.pid}"
        return f"{UNIX}{self.path}" if self.path is not None else f"{self.host}:{self.port}"

    @property
    def here(self) -> bool:
        """The simulator shares this host's CPUs."""
        return self.path is not None or self.pair is not None or is_loopback(self.host)

    @property
    def tcp(self) -> bool:
        return self.path is None and self.pair is None

    async def connect(self, protocol: Callable[[], _P],
                      tls: ssl.SSLContext | None = None) -> tuple[asyncio.BaseTransport, _P]:
        """A connection; over TCP with `tls`, whose handshake checks the serve's certificate
        against this address."""
        import asyncio

        from encdyn.distributed.tls import HANDSHAKE_TIMEOUT_S

        loop = asyncio.get_running_loop()
        if self.pair is not None:
            return await loop.create_unix_connection(protocol, sock=self.pair)
        if self.path is not None:
            return await loop.create_unix_connection(protocol, self.path)
        if tls is None:
            return await loop.create_connection(protocol, self.host, self.port)
        return await loop.create_connection(protocol, self.host, self.port, ssl=tls,
                                            server_hostname=self.host,
                                            ssl_handshake_timeout=HANDSHAKE_TIMEOUT_S)


def parse_address(text: str, where: str) -> Address:
    if text.startswith(UNIX):
        path = text[len(UNIX):]
        if (not path or any(c.isspace() or c == "\0" for c in path)
                or len(path.encode(errors="surrogateescape")) > MAX_SOCKET_PATH_BYTES):
            raise UserError(f"{where}: expected unix:PATH, a socket path of 1..{MAX_SOCKET_PATH_BYTES} bytes "
                            f"without spaces, got {quoted(text)}")
        return Address(path=path)
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise UserError(f"{where}: expected HOST:PORT (a port 0..65535) or unix:PATH, got {quoted(text)}")
    return Address(host, int(port))


def is_loopback(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"
