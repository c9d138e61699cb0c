"""The one exception type for user errors: the CLI prints it without a traceback and exits 2."""


class UserError(Exception):
    """Bad input from the user. The message names the file, field, variable or parameter
    concerned and what was expected."""
