"""`encdyn serve`: a mosaik simulator process that runs FMUs for `encdyn run --engine mosaik`
(docs/distributed.md). mosaik and FMPy are imported in the handler."""

from __future__ import annotations

import argparse
import socket
from pathlib import Path

from encdyn.errors import UserError


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("serve", help="run FMUs as a mosaik simulator for distributed runs",
                              description="Listen for mosaik connections from `encdyn run --engine mosaik` "
                              "and run the FMUs of one site per connection: models from --fmus DIR (the "
                              "graph names them), or, without --fmus, the FMU paths the run sends. The "
                              "channel is unauthenticated plain TCP: listen on loopback or a private "
                              "network only, or on a Unix socket (its user's alone). SIGTERM stops it.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--listen", metavar="HOST:PORT|unix:PATH",
                       help="address to listen on (default 127.0.0.1:0, an ephemeral port; the chosen "
                       "address is printed), or a Unix socket to create at PATH (mode 0600, removed on "
                       "exit; nothing may be there before)")
    where.add_argument("--fd", type=int, metavar="N", help="serve the one connection inherited as file "
                       "descriptor N, a connected stream socket, and exit when it closes (how a run starts "
                       "its own simulators)")
    p.add_argument("--fmus", type=Path, metavar="DIR", help="serve the models in this directory (by name) "
                   "and refuse FMU paths")
    p.add_argument("--once", action="store_true", help="exit when the first connection closes")
    p.add_argument("--quiet", action="store_true", help="do not log connections and instantiations")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    import uvloop

    from encdyn.distributed.address import parse_address
    from encdyn.distributed.fmusim import FmuSimulator, FmuStore
    from encdyn.distributed.serve import serve

    at = _inherited(args.fd) if args.fd is not None else parse_address(args.listen or "127.0.0.1:0",
                                                                        "--listen")
    if args.fmus is not None and not args.fmus.is_dir():
        raise UserError(f"--fmus {args.fmus}: not a directory (expected a directory of .fmu files)")
    store = FmuStore(args.fmus.resolve() if args.fmus is not None else None)
    log = (lambda text: None) if args.quiet else None
    what = f"FMUs from {store.directory}" if store.directory else "FMU paths from the master"
    uvloop.run(serve(at, lambda say: FmuSimulator(store, say), what, once=args.once, log=log))
    return 0


def _inherited(fd: int) -> socket.socket:
    expected = "expected a connected stream socket this process inherited, above 2"
    if fd <= 2:
        raise UserError(f"--fd {fd}: a standard stream or none ({expected})")
    try:
        sock = socket.socket(fileno=fd)
    except OSError as exc:
        raise UserError(f"--fd {fd}: {exc.strerror or exc} ({expected})") from None
    if sock.type != socket.SOCK_STREAM:
        raise UserError(f"--fd {fd}: not a stream socket ({expected})")
    try:
        sock.getpeername()  # a listening or unconnected socket has no peer
    except OSError:
        raise UserError(f"--fd {fd}: not connected ({expected})") from None
    return sock
