"""``ros2 run PKG EXE [args...]`` where ros2cli exists, and otherwise the same lookup it does.

``ros2 run`` finds the package's prefix in the ament index (``AMENT_PREFIX_PATH``) and executes
``<prefix>/lib/PKG/EXE`` with the arguments unchanged. ros2cli is not on every machine (it is
not among the PyPI wheels), so this module does that lookup itself; scripts/ros2_run.sh and the
experiment's process launcher both go through :func:`command`. ``CYBORG_NO_ROS2CLI=1`` forces
the lookup even where ``ros2`` exists.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from .cli import EXIT_FAILED, EXIT_USAGE

__all__ = ["ExecutableNotFound", "command", "main"]

EXIT_NOT_FOUND = EXIT_FAILED  # as ``ros2 run`` exits for a package or executable it cannot find


class ExecutableNotFound(LookupError):
    """The package is not in the ament index, or has no such executable."""


def command(
    package: str, executable: str, arguments: list[str] | tuple[str, ...] = ()
) -> list[str]:
    """The argv that runs ``executable`` of ``package`` with ``arguments``, as ``ros2 run``
    would."""
    if shutil.which("ros2") and os.environ.get("CYBORG_NO_ROS2CLI", "0") != "1":
        return ["ros2", "run", package, executable, *arguments]
    return [str(executable_path(package, executable)), *arguments]


def executable_path(package: str, executable: str) -> Path:
    """``<prefix>/lib/<package>/<executable>`` of the first prefix that has ``package``."""
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        if not (Path(prefix) / "share/ament_index/resource_index/packages" / package).exists():
            continue
        lib = Path(prefix) / "lib" / package
        path = lib / executable
        if path.is_file() and os.access(path, os.X_OK):
            return path
        there = sorted(p.name for p in lib.glob("*") if p.is_file() and os.access(p, os.X_OK))
        raise ExecutableNotFound(
            f"No executable found: package '{package}' has no '{executable}' in {lib}/\n"
            f"executables of {package}: {' '.join(there)}"
        )
    raise ExecutableNotFound(
        f"Package '{package}' not found in AMENT_PREFIX_PATH (did scripts/setup.sh run?)"
    )


def main(argv: list[str] | None = None) -> int:
    """Replace this process with the executable; the exit code is the executable's."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 2:
        print("usage: ros2_run.sh PKG EXE [args...]", file=sys.stderr)
        return EXIT_USAGE
    try:
        argv_to_run = command(args[0], args[1], args[2:])
    except ExecutableNotFound as exc:
        print(exc, file=sys.stderr)
        return EXIT_NOT_FOUND
    os.execvp(argv_to_run[0], argv_to_run)
    return EXIT_NOT_FOUND  # not reached: exec replaced the process


if __name__ == "__main__":
    sys.exit(main())
