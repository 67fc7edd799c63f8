"""The one exception type for bad input."""


class BadInput(ValueError):
    """Bad input: a parameter file, a parameter value, a command-line option or an engine.

    The message is one line that names the culprit (file, key, value) and the problem; the
    command line prints it and exits with status 2.
    """
