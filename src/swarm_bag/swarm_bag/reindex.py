"""reindex: make a recording cut short (SIGKILL, power loss) a complete rosbag2 bag again, like
``ros2 bag reindex``: unfinished MCAP files rewritten with their summaries (originals kept as
``NAME.mcap.unindexed``), ``metadata.yaml`` written from the files.

    reindex DIR
"""

from __future__ import annotations

import argparse
import sys

from cyborg_common.cli import InputError, run_cli

from .bag import BAG_ERRORS, Bag
from .recover import reindex
from .types import typestore


def main(argv: list[str] | None = None) -> int:
    """Reindex a bag directory and say what it now holds; the exit code."""
    ap = argparse.ArgumentParser(prog="reindex", description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="the bag directory")
    args = ap.parse_args(argv if argv is not None else sys.argv[1:])
    return run_cli("reindex", lambda: reindex_bag(args.bag), BAG_ERRORS)


def reindex_bag(path: str) -> None:
    """Reindex the bag at ``path`` and print what it holds."""
    try:
        metadata = reindex(path, typestore())
    except (OSError, ValueError) as exc:
        raise InputError(str(exc)) from exc
    bag = Bag(path)
    total = sum(t.count for t in bag.topics.values())
    print(f"reindex: wrote {metadata}: {total} messages on {len(bag.topics)} topics")
