"""info: a bag's topics, types, message counts and duration, like ``ros2 bag info``."""

from __future__ import annotations

import argparse
import sys

from cyborg_common.cli import run_cli

from .bag import BAG_ERRORS, Bag


def main(argv: list[str] | None = None) -> int:
    """Print a bag's topics, types, counts and duration; the exit code."""
    ap = argparse.ArgumentParser(prog="info", description="describe a bag")
    ap.add_argument("bag")
    args = ap.parse_args(argv if argv is not None else sys.argv[1:])
    return run_cli("info", lambda: describe(Bag(args.bag)), BAG_ERRORS)


def describe(bag: Bag) -> None:
    """Print what ``bag`` holds."""
    duration = bag.duration
    total = sum(t.count for t in bag.topics.values())
    print(f"Bag:        {bag.path}")
    print(f"Storage:    {'mcap (lone file)' if bag.is_lone_mcap else 'rosbag2'}")
    if bag.unfinished:
        print(
            "Unfinished: a recording cut short, read up to its last complete record"
            + ("" if bag.is_lone_mcap else f"; `swarm_bag reindex {bag.path}` completes it")
        )
    if bag.mcap_files and not bag.is_lone_mcap:
        print(f"Files:      {', '.join(p.name for p in bag.mcap_files)}")
    print(f"Duration:   {duration:.3f} s")
    print(f"Messages:   {total}")
    print("Topics:")
    width = max((len(t) for t in bag.topics), default=0)
    for name in sorted(bag.topics):
        t = bag.topics[name]
        print(f"  {name:<{width}}  {t.msgtype:<38} {t.count:>9}")
