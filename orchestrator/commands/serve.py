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
                              "and run the FMUs of one site per connection: only the models of --fmus DIR "
                              "(the graph names them). Over TCP every connection is mutual TLS 1.3 with the "
                              "deployment's certificates (`encdyn cert`); a Unix socket is its user's alone. "
                              "SIGTERM stops it.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--listen", metavar="HOST:PORT|unix:PATH",
                       help="address to listen on (default 127.0.0.1:0, an ephemeral port; the chosen "
                       "address is printed), or a Unix socket to create at PATH (mode 0600, removed on "
                       "exit; nothing may be there before)")
    where.add_argument("--fd", type=int, metavar="N", help="serve the one connection inherited as file "
                       "descriptor N, a connected stream socket, and exit when it closes (how a run starts "
                       "its own simulators: then the run's FMU paths are served)")
    p.add_argument("--fmus", type=Path, metavar="DIR", help="the repository: serve the models in this "
                   "directory (by name), and open no file outside it (required with --listen)")
    p.add_argument("--tls", type=Path, metavar="DIR", help="this serve's certificate, key and CA, the folder "
                   "`encdyn cert issue` made (cert.pem, key.pem, ca.pem)")
    p.add_argument("--tls-cert", type=Path, metavar="FILE", help="this serve's certificate (PEM)")
    p.add_argument("--tls-key", type=Path, metavar="FILE", help="its private key (PEM)")
    p.add_argument("--tls-ca", type=Path, metavar="FILE", help="the deployment CA's certificate (PEM): only "
                   "clients with a certificate it signed are let in")
    p.add_argument("--insecure-loopback", action="store_true", help="listen on a loopback TCP address "
                   "without TLS: every local user can connect (tests, benchmarks)")
    p.add_argument("--secret", action="append", default=[], metavar="MODEL=FILE",
                   help="grant model MODEL the secret key file FILE of --fmus DIR as its keyFile "
                   "(repeatable; without it a serve hands out no secret key file)")
    p.add_argument("--once", action="store_true", help="exit when the first connection closes")
    p.add_argument("--quiet", action="store_true", help="do not log connections and instantiations")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    import uvloop

    from encdyn.distributed.address import is_loopback, parse_address
    from encdyn.distributed.fmusim import FmuSimulator, FmuStore
    from encdyn.distributed.serve import serve
    from encdyn.distributed.tls import tls_option

    at = _inherited(args.fd) if args.fd is not None else parse_address(args.listen or "127.0.0.1:0",
                                                                        "--listen")
    if args.fmus is None and args.fd is None:  # a peer that can connect names only its models
        raise UserError("--fmus: missing (expected the directory of .fmu files this serve runs: a serve that "
                        "listens loads nothing from outside its repository)")
    if args.fmus is not None and not args.fmus.is_dir():
        raise UserError(f"--fmus {args.fmus}: not a directory (expected a directory of .fmu files)")
    files = tls_option(args.tls, args.tls_cert, args.tls_key, args.tls_ca, "encdyn serve")
    tcp = not isinstance(at, socket.socket) and at.path is None
    if files is not None and not tcp:
        raise UserError("--tls: only for a TCP --listen (a Unix socket or an inherited connection has no "
                        "TLS: the kernel says who connects)")
    if tcp and files is None and not (args.insecure_loopback and is_loopback(at.host)):
        raise UserError(f"--listen {at}: TCP without TLS (expected --tls DIR, the folder `encdyn cert issue` "
                        "made; or, on a loopback address only, --insecure-loopback)")
    tls = files.context(server=True, where="encdyn serve --tls") if files is not None else None
    store = FmuStore(args.fmus, _grants(args.secret, args.fmus))
    log = (lambda text: None) if args.quiet else None
    what = f"FMUs from {store.directory}" if store.directory else "FMU paths from the run that started it"
    what += ", mutual TLS" if tls is not None else ""
    uvloop.run(serve(at, lambda say: FmuSimulator(store, say), what, once=args.once, log=log, tls=tls))
    return 0


def _grants(given: list[str], fmus: Path | None) -> dict[str, str]:
    """--secret MODEL=FILE: each a model of the repository and a secret key file in it."""
    from encdyn.distributed.fmusim import FmuStore, key_kind

    out: dict[str, str] = {}
    for text in given:
        model, sep, file = text.partition("=")
        if fmus is None or not sep:
            raise UserError(f"--secret {text}: expected MODEL=FILE, a model of --fmus DIR and its secret key "
                            "file there")
        path = FmuStore(fmus).inside(file)
        if path is None or key_kind(path) != "secret":
            raise UserError(f"--secret {text}: {file} is not a secret key file in {fmus} (expected one of "
                            "`encdyn cipher keygen`)")
        if (path.stat().st_mode & 0o077) != 0:
            raise UserError(f"--secret {text}: {path} is readable by others (mode "
                            f"{path.stat().st_mode & 0o777:o}; expected 0600)")
        out[model] = file
    return out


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
