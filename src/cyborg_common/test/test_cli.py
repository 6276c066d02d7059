"""How the executables end (cyborg_common.cli): a message naming the executable, and an exit
code from the kind of error."""

from __future__ import annotations

import pytest

from cyborg_common.cli import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    EXIT_USAGE,
    CliError,
    InputError,
    UsageError,
    run_cli,
)
from cyborg_common.config import CONFIG_ERRORS, ConfigError


def raising(exc: BaseException):
    def body() -> None:
        raise exc

    return body


def test_the_bodys_code_is_the_exit_code():
    assert run_cli("tool", lambda: None) == EXIT_OK
    assert run_cli("tool", lambda: 7) == 7


@pytest.mark.parametrize(
    "error, code",
    [
        (CliError("the graph stopped"), EXIT_FAILED),
        (UsageError("--out exists already"), EXIT_USAGE),
        (InputError("not a bag"), EXIT_BAD_INPUT),
        (ConfigError("'x' is invalid"), EXIT_USAGE),  # a package error of the kinds given
        (KeyboardInterrupt(), EXIT_INTERRUPTED),
    ],
)
def test_each_kind_of_error_is_one_line_naming_the_executable_and_its_code(capsys, error, code):
    assert run_cli("tool", raising(error), CONFIG_ERRORS) == code
    message = "interrupted" if isinstance(error, KeyboardInterrupt) else str(error)
    assert capsys.readouterr().err == f"tool: {message}\n"


def test_the_first_kind_that_matches_wins_and_an_unknown_error_is_not_hidden(capsys):
    kinds = ((ConfigError, 5), (ValueError, 6))
    assert run_cli("tool", raising(ConfigError("bad")), kinds) == 5
    assert run_cli("tool", raising(ValueError("odd")), kinds) == 6
    with pytest.raises(ZeroDivisionError):  # a bug keeps its traceback
        run_cli("tool", raising(ZeroDivisionError()), kinds)
