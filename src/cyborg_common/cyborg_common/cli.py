"""How every executable that is not a node ends (nodes end through :mod:`node_main`): its errors
as one line naming it, and an exit code from the kind of error, the same for all of them.

An executable's body returns its exit code (or None for success) and raises :class:`CliError`
for what the user must read: :class:`UsageError` for a wrong command line or configuration,
:class:`InputError` for an input it cannot read, a plain :class:`CliError` for work that failed.
A package's own errors (a bag's, a graph's) are mapped to a kind once, in the ``errors`` its
executables pass.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_FAILED",
    "EXIT_INTERRUPTED",
    "EXIT_OK",
    "EXIT_USAGE",
    "CliError",
    "ErrorKinds",
    "InputError",
    "UsageError",
    "run_cli",
]

EXIT_OK = 0
EXIT_FAILED = 1  # the work could not be done: a graph that failed, a run that did not finish
EXIT_USAGE = 2  # the command line or the configuration is wrong (argparse's own code)
EXIT_BAD_INPUT = 3  # an input cannot be read: a bag, a file
EXIT_INTERRUPTED = 130  # Ctrl-C, as a shell reports it

ErrorKinds = Sequence[tuple[type[BaseException], int]]


class CliError(Exception):
    """Work that failed; the message is what the user reads after the executable's name."""

    exit_code = EXIT_FAILED


class UsageError(CliError):
    """A wrong command line or configuration."""

    exit_code = EXIT_USAGE


class InputError(CliError):
    """An input that cannot be read."""

    exit_code = EXIT_BAD_INPUT


def run_cli(name: str, body: Callable[[], int | None], errors: ErrorKinds = ()) -> int:
    """``body()``'s exit code; a :class:`CliError`, or an exception of ``errors`` (pairs of an
    exception type and its exit code, the first match wins), printed on stderr as
    ``name: message`` with its code; Ctrl-C as ``name: interrupted`` with 130."""
    try:
        code = body()
    except CliError as exc:
        return _failed(name, exc, exc.exit_code)
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:
        for kind, exit_code in errors:
            if isinstance(exc, kind):
                return _failed(name, exc, exit_code)
        raise
    return EXIT_OK if code is None else code


def _failed(name: str, exc: BaseException, code: int) -> int:
    print(f"{name}: {exc}", file=sys.stderr)
    return code
