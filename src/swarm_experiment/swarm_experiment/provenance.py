"""What made a run, for its bag's ``custom_data``: the project's commit and the command line."""

from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
from collections.abc import Sequence
from pathlib import Path

__all__ = ["commit", "provenance", "trial_code_digest", "workspace"]


CODE = ("src", "config", "scripts")
"""What a run's outcome depends on: a change under these marks its commit dirty (docs and tests
do not, so a batch writing into docs/ or a test being edited meanwhile leaves it clean)."""


TRIAL_PACKAGES = (
    "arena_sim",
    "backpack_radio",
    "cyborg_common",
    "mocap_bridge",
    "onboard_localiser",
    "stim_tracker",
    "tgi_planner",
)
TRIAL_MODULES = ("arrival", "entanglement", "execution", "graph", "headless", "metrics", "records")
"""What a headless trial runs: these packages and swarm_experiment's modules, with config/."""


def workspace() -> Path:
    """The repository commands run in (CYBORG_WS, which scripts/env.sh sets; else this source
    tree's): where a declaration's relative paths point."""
    return Path(os.environ.get("CYBORG_WS", Path(__file__).resolve().parents[3]))


def trial_code_digest() -> str:
    """A digest (16 hex digits) of the code and configuration a headless trial runs: stored
    results made under another digest may come out otherwise now."""
    root = workspace()
    files = [p for pkg in TRIAL_PACKAGES for p in (root / "src" / pkg / pkg).rglob("*.py")]
    files += [root / "src/swarm_experiment/swarm_experiment" / f"{m}.py" for m in TRIAL_MODULES]
    files += [p for p in (root / "config").rglob("*") if p.is_file()]
    digest = hashlib.sha256()
    for path in sorted(files):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def commit() -> str:
    """The workspace's commit (12 hex digits), with ``-dirty`` when the code or configuration
    differs from it; 'unknown' outside a git checkout."""
    root = workspace()

    def git(*args: str) -> str | None:
        try:
            out = subprocess.run(
                ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10
            )
        except (OSError, subprocess.SubprocessError):
            return None
        return out.stdout.strip() if out.returncode == 0 else None

    head = git("rev-parse", "--short=12", "HEAD")
    if not head:
        return "unknown"
    changed = git("status", "--porcelain", "--", *CODE)
    return head + ("-dirty" if changed else "")


def provenance(argv: Sequence[str], parameter_files: Sequence[Path] = ()) -> dict[str, str]:
    """The commit, the command line and the parameter files of a run."""
    files = ", ".join(str(Path(p).resolve()) for p in parameter_files) or "config/ defaults"
    return {"commit": commit(), "command": shlex.join(argv), "parameter_files": files}
