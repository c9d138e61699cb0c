"""`encdyn cert`: the deployment's certificates for mutual TLS between a run and its serves
(docs/distributed.md, "Security"). The cryptography package is imported in the handlers."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("cert", help="make the certificates of a distributed deployment",
                              description="A certificate authority and the certificates it signs, for "
                              "mutual TLS 1.3 between `encdyn run --engine mosaik` and `encdyn serve`. Keys "
                              "are written with mode 0600 and never overwritten.")
    sub = p.add_subparsers(dest="cert_command", required=True, metavar="{init,issue}")
    init = sub.add_parser("init", help="create a certificate authority in DIR (ca.pem, ca-key.pem)")
    init.add_argument("dir", type=Path, metavar="DIR")
    init.set_defaults(func=run_init)
    issue = sub.add_parser("issue", help="issue a certificate for a serve or a run, in CA/NAME/",
                           description="Write CA/NAME/cert.pem, key.pem (0600) and ca.pem: the folder that "
                           "`encdyn serve --tls` and a graph's experiment.tls name.")
    issue.add_argument("name", metavar="NAME", help="who it is for (a folder name): a serve or a run")
    issue.add_argument("--ca", type=Path, default=Path("."), metavar="DIR",
                       help="the certificate authority's folder (default: the working directory)")
    issue.add_argument("--host", action="append", default=[], metavar="HOST",
                       help="a host name or IP address the serve is reached at, as graphs write it in "
                       "'at' (repeatable; none for a run's certificate)")
    issue.add_argument("--days", type=int, default=365, help="validity in days (default 365)")
    issue.set_defaults(func=run_issue)


def run_init(args: argparse.Namespace) -> int:
    from encdyn.distributed.tls import CA_CERT, CA_KEY, init_ca

    init_ca(args.dir)
    print(f"encdyn cert: certificate authority in {args.dir} ({CA_CERT}; its key {CA_KEY}, mode 0600: keep "
          "it apart from every serve)")
    return 0


def run_issue(args: argparse.Namespace) -> int:
    from encdyn.distributed.tls import issue
    from encdyn.errors import UserError

    if not 1 <= args.days <= 36500:
        raise UserError(f"--days: expected 1..36500, got {args.days}")
    folder = issue(args.ca, args.name, args.host, args.days)
    print(f"encdyn cert: {folder}/ (cert.pem, key.pem mode 0600, ca.pem) for "
          + (", ".join(args.host) if args.host else "a run (no host)"))
    return 0
