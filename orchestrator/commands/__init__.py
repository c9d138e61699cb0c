"""One module per `encdyn` subcommand. Each exposes `register(subparsers)`, which adds its
parser and sets `func(args) -> int` as the handler. The CLI discovers them here."""
