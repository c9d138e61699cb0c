"""The `encdyn` command line. Subcommands live in orchestrator/commands/ and are discovered,
so adding one never touches this file."""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import pkgutil
import signal
import sys
import threading

from encdyn import backends, commands
from encdyn.atomic import WriteError
from encdyn.errors import PeerError, UserError, bounded, quoted
from encdyn.sweep import functions


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="encdyn", description="Simulate and evaluate encrypted dynamic systems with FMUs."
    )
    parser.add_argument("--allow-backend", action="append", default=[], metavar="PATH",
                        help="allow loading this cipher backend library by path (repeatable; "
                        "data files select bundled backends by name only)")
    parser.add_argument("--allow-point-function", action="append", default=[], metavar="MODULE:FUNCTION",
                        help="allow a sweep spec to run this point function (repeatable; specs name "
                        "bundled point functions only)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(sub)
    return parser


def _chosen(parser: argparse.ArgumentParser, args: argparse.Namespace) -> argparse.ArgumentParser:
    """The innermost subcommand parser the arguments selected (`encdyn cipher info`)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and getattr(args, action.dest, None):
            return _chosen(action.choices[getattr(args, action.dest)], args)
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM, taken as a Ctrl-C is: a command's own cleanup runs (the simulator processes it
    started, its temporary folders), where the signal's default would leave them."""


def _terminated(signum: int, frame: object) -> None:
    raise Terminated


def _standard_streams_open() -> None:
    """/dev/null on a standard stream the command was started without (`<&-`, `2>&-`): otherwise
    the next descriptor opened takes its number, where a child's redirection or the event loop
    (libuv refuses to own 0-2) would break it; and Python's sys.stderr (None then) is opened on
    it, so that a message has somewhere to go rather than failing the command."""
    for fd, name, mode in ((0, "stdin", "r"), (1, "stdout", "w"), (2, "stderr", "w")):
        try:
            os.fstat(fd)
        except OSError:
            os.open(os.devnull, os.O_RDWR)  # the lowest free descriptor: this one
        if getattr(sys, name) is None:
            setattr(sys, name, open(fd, mode, closefd=False))  # the process's own stream


# A write to stdout that fails for these (`> /dev/full`, a full disk, a quota): one line, exit 1.
_OUTPUT_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EFBIG)


def main(argv: list[str] | None = None) -> int:
    _standard_streams_open()
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # argparse reports them with the top-level usage; the subcommand's says more
        _chosen(parser, args).error(f"unrecognized arguments: {' '.join(extra)}")
    here = threading.current_thread() is threading.main_thread()  # signal handlers live there only
    previous = signal.signal(signal.SIGTERM, _terminated) if here else None
    try:
        for path in args.allow_backend:
            backends.allow(path)
        for name in args.allow_point_function:
            functions.allow(name)
        code = int(args.func(args))
        sys.stdout.flush()  # a failing write to stdout (`> /dev/full`) is this command's, not the exit's
        return code
    except UserError as exc:
        print(f"encdyn {args.command}: error: {bounded(str(exc))}", file=sys.stderr)
        return 2
    except (WriteError, PeerError) as exc:
        print(f"encdyn {args.command}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, Terminated)
        print(f"encdyn {args.command}: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
        return 128 + (signal.SIGTERM if terminated else signal.SIGINT)
    except BrokenPipeError:
        # the reader went away (`encdyn ... | head`): stop quietly, as a killed pipe stage does;
        # point stdout at /dev/null so the interpreter's final flush cannot fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:  # a path given that no system call takes: bad input
            print(f"encdyn {args.command}: error: {quoted(str(exc.filename))}: {exc.strerror} (expected a "
                  "path of at most 4096 bytes, each name at most 255)", file=sys.stderr)
            return 2
        if exc.errno not in _OUTPUT_ERRNOS or exc.filename is not None:  # not a standard stream's
            raise
        print(f"encdyn {args.command}: cannot write its output: {exc.strerror} "
              f"({errno.errorcode[exc.errno]})", file=sys.stderr)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # the final flush fails no more
        return 1
    finally:
        if here:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
