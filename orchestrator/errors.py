"""The one exception type for user errors: the CLI prints it without a traceback and exits 2."""

import re


class UserError(Exception):
    """Bad input from the user. The message names the file, field, variable or parameter
    concerned and what was expected."""


QUOTE_LIMIT = 200  # characters of a user's value a message repeats at most


NAMES_LIMIT = 40  # names a message lists at most (an FMU may have thousands of variables)


def listed(names: list[str], limit: int = NAMES_LIMIT) -> str:
    """Names for a message, comma-separated: the first `limit` and how many more there are."""
    head = ", ".join(names[:limit]) or "none"
    return head if len(names) <= limit else f"{head}, ... ({len(names) - limit} more)"


def quoted(value: object, limit: int = QUOTE_LIMIT) -> str:
    """repr of a value for a message, cut to `limit` characters: a huge input is named, not echoed."""
    return cut(repr(value), limit)


def cut(text: str, limit: int = QUOTE_LIMIT) -> str:
    """Text for a message, cut to `limit` characters and saying how long it was."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


class PeerError(Exception):
    """A peer the command needs failed (a serve unreachable, silent or breaking the protocol),
    not the input: the CLI prints it and exits 1, as for the same fault during a run."""


_LONG_WORD = re.compile(rf"\S{{{QUOTE_LIMIT + 1},}}")


def bounded(message: str) -> str:
    """A message with every run of more than QUOTE_LIMIT characters without a space (a path of
    5000 characters, a value pasted whole) cut as `cut` does: what is expected stays readable."""
    return _LONG_WORD.sub(lambda m: cut(m.group(0)), message)
