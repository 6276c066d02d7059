"""What made a run, for its bag's ``custom_data``: the project's commit and the command line."""

from __future__ import annotations

import os
import shlex
import subprocess
from collections.abc import Sequence
from pathlib import Path

__all__ = ["commit", "provenance"]


def commit() -> str:
    """The workspace's commit (``git describe --always --dirty``), or 'unknown' outside a git
    checkout."""
    root = Path(os.environ.get("CYBORG_WS", Path(__file__).resolve().parents[3]))
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


def provenance(argv: Sequence[str], parameter_files: Sequence[Path] = ()) -> dict[str, str]:
    """The commit, the command line and the parameter files of a run."""
    files = ", ".join(str(Path(p).resolve()) for p in parameter_files) or "config/ defaults"
    return {"commit": commit(), "command": shlex.join(argv), "parameter_files": files}
