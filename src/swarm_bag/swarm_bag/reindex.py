"""reindex: make a recording cut short (SIGKILL, power loss) a complete rosbag2 bag again, like
``ros2 bag reindex``: unfinished MCAP files rewritten with their summaries (originals kept as
``NAME.mcap.unindexed``), ``metadata.yaml`` written from the files.

    reindex DIR
"""

from __future__ import annotations

import argparse
import sys

from .bag import Bag, BagError
from .recover import reindex
from .types import typestore

EXIT_FAILED = 3


def main(argv: list[str] | None = None) -> None:
    """Reindex a bag directory and say what it now holds."""
    ap = argparse.ArgumentParser(prog="reindex", description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="the bag directory")
    args = ap.parse_args(argv if argv is not None else sys.argv[1:])
    try:
        metadata = reindex(args.bag, typestore())
        bag = Bag(args.bag)
    except (OSError, ValueError, BagError) as exc:
        print(f"reindex: {exc}", file=sys.stderr)
        sys.exit(EXIT_FAILED)
    total = sum(t.count for t in bag.topics.values())
    print(f"reindex: wrote {metadata}: {total} messages on {len(bag.topics)} topics")
