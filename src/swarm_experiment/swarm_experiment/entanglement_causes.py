"""What precedes an entanglement, from any run's records: the two claims the paper makes of where
its entanglements come from, measured (#38's question of which mechanism decides the finding).

    entanglement_causes BAG... --out DIR
    entanglement_causes --batch BATCH_DIR --out DIR [--jobs J]

The paper's Discussion: "cyborgs instinctively avoid collisions with neighbors during free
movement", and "when two cyborgs approached each other too closely and the separation rule from
the conventional BOIDS algorithm was applied to stimulate the cyborgs to move away from each
other, they failed to separate and instead became entangled" (Fig. 4d). Two measures, one each:

- :func:`onset_states`: a run's entanglements (both counts of :mod:`.entanglement`) by how many
  of the pair were stimulated when the episode began: none (two free insects), one or both;
- :func:`contact_outcomes`: each pulse applied to a follower whose marker was within
  :data:`~.entanglement.CLOSE_DISTANCE_M` of a neighbour's (a pulse in contact), and what came
  of it within :data:`~.entanglement.STIMULATED_WITHIN_S` (a response's length): the follower
  got clear of every neighbour first (separated), its body came to overlap a neighbour's first
  (overlapped), or neither (still close); a pulse while its body already overlapped another is
  counted apart. Followers only: the leader's conventional control is the same under every
  algorithm.

A batch's trials are run again (:mod:`.reproduced`, each checked against its committed metrics);
bags are read as ``report`` reads them. ``DIR/causes.md`` and ``DIR/causes.json`` hold, per
algorithm, each trial's counts and the pooled shares with 95 % intervals over trials.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from cyborg_common.cli import InputError, run_cli
from swarm_bag.bag import Bag

from .comparison import _level
from .entanglement import CLOSE_DISTANCE_M, STIMULATED_WITHIN_S, Episode
from .errors import ERRORS
from .metrics import RunData, entanglement_episodes, overlapping_episodes
from .provenance import commit
from .report import run_from_bag
from .reproduced import reproduced

__all__ = [
    "OUTCOMES",
    "Causes",
    "causes",
    "causes_markdown",
    "contact_outcomes",
    "main",
    "nearest_neighbour",
    "onset_states",
]

SEPARATED, OVERLAPPED, STILL_CLOSE, ALREADY_OVERLAPPING = (
    "separated",
    "overlapped",
    "still close",
    "already overlapping",
)
OUTCOMES = (SEPARATED, OVERLAPPED, STILL_CLOSE, ALREADY_OVERLAPPING)
RESAMPLES = 2000  # bootstrap draws of the trials for each pooled share's interval


def onset_states(episodes: Sequence[Episode]) -> tuple[int, int, int]:
    """How many of ``episodes`` began with none, one and both of the pair stimulated."""
    counts = [0, 0, 0]
    for e in episodes:
        counts[sum(e.stimulated)] += 1
    return counts[0], counts[1], counts[2]


def nearest_neighbour(x: np.ndarray, y: np.ndarray, tracked: np.ndarray) -> np.ndarray:
    """(k, n) m from each cyborg's marker to its nearest tracked neighbour's at each state (``x``,
    ``y`` (k, n) m, ``tracked`` (k, n) bool); inf with no tracked neighbour, NaN where the cyborg
    itself is untracked (nothing is known of it)."""
    d = np.hypot(x[:, :, None] - x[:, None, :], y[:, :, None] - y[:, None, :])
    seen = tracked[:, :, None] & tracked[:, None, :] & ~np.eye(x.shape[1], dtype=bool)
    nearest = np.where(seen, d, np.inf).min(axis=2, initial=np.inf)
    return np.where(tracked, nearest, np.nan)


def contact_outcomes(
    times: np.ndarray,
    nearest: np.ndarray,
    ids: np.ndarray,
    pulses: Sequence[tuple[float, int]],
    overlaps: Sequence[Episode],
) -> list[str]:
    """The outcome (one of :data:`OUTCOMES`) of each of ``pulses`` ((t s, cyborg id)) applied in
    contact, in their order; ``nearest`` as :func:`nearest_neighbour` gives it at ``times``
    ((k,) s, sorted), ``overlaps`` the run's overlap episodes. A pulse before the first state,
    to an unknown id or out of contact is left out."""
    column = {int(c): j for j, c in enumerate(ids)}
    own: dict[int, list[tuple[float, float]]] = {}
    for e in overlaps:
        for cid in e.ids:
            own.setdefault(cid, []).append((e.start, e.end))
    outcomes: list[str] = []
    for t, cid in pulses:
        j = column.get(int(cid))
        i = int(np.searchsorted(times, t, side="right")) - 1
        if j is None or i < 0 or not nearest[i, j] < CLOSE_DISTANCE_M:
            continue
        spans = own.get(int(cid), [])
        if any(start <= t <= end for start, end in spans):
            outcomes.append(ALREADY_OVERLAPPING)
            continue
        until = t + STIMULATED_WITHIN_S
        end = int(np.searchsorted(times, until, side="right"))
        clear = np.flatnonzero(nearest[i:end, j] >= CLOSE_DISTANCE_M)
        cleared = float(times[i + clear[0]]) if len(clear) else math.inf
        overlapped = min((s for s, _ in spans if t < s <= until), default=math.inf)
        if math.isinf(cleared) and math.isinf(overlapped):
            outcomes.append(STILL_CLOSE)
        else:
            outcomes.append(OVERLAPPED if overlapped < cleared else SEPARATED)
    return outcomes


class Causes(NamedTuple):
    """One run's measures: episodes by onset state (none, one, both stimulated), the pulses
    applied to followers, and the outcomes of those in contact."""

    algorithm: str
    close: tuple[int, int, int]  # markers under 6 cm (Fig. 4d)
    overlapping: tuple[int, int, int] | None  # bodies overlapping (Fig. 4b); None without headings
    follower_pulses: int
    contact: dict[str, int]  # outcome -> pulses in contact


def causes(run: RunData) -> Causes:
    """:class:`Causes` of ``run``."""
    overlaps = overlapping_episodes(run)
    follower_pulses = [(p.time, p.cyborg_id) for p in run.applied if p.cyborg_id != run.leader_id]
    outcomes = contact_outcomes(
        run.times,
        nearest_neighbour(run.x, run.y, run.tracked),
        run.ids,
        follower_pulses,
        overlaps or [],
    )
    return Causes(
        run.algorithm,
        onset_states(entanglement_episodes(run)),
        None if overlaps is None else onset_states(overlaps),
        len(follower_pulses),
        {o: outcomes.count(o) for o in OUTCOMES},
    )


def _per_trial(v: Sequence[float] | np.ndarray) -> str:
    return _level(np.asarray(v, dtype=float))  # as the comparison's table writes a level


def _pooled(parts: np.ndarray, wholes: np.ndarray) -> str:
    """The share sum(parts) / sum(wholes) over trials, with a 95 % interval from resampled
    trials."""
    if wholes.sum() == 0:
        return "n/a (none)"
    rng = np.random.default_rng(1)
    k = rng.integers(0, len(parts), (RESAMPLES, len(parts)))
    draws = parts[k].sum(axis=1) / np.maximum(wholes[k].sum(axis=1), 1)
    low, high = np.percentile(draws, [2.5, 97.5])
    return f"{parts.sum() / wholes.sum():.2f} [{low:.2f}, {high:.2f}]"


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.2f}" if b > 0 else "n/a"


def causes_markdown(by_algorithm: dict[str, list[Causes]], made_by: str) -> str:
    """The page: per algorithm, each measure over its trials; then what the paper's safety
    finding (TGI / BOIDS under 0.15) asks of them, when both ran."""
    names = list(by_algorithm)
    lines = [
        "# What precedes an entanglement",
        "",
        f"Made by `{made_by}` at commit {commit()}. Per trial: mean +- standard deviation over "
        "trials; shares: pooled over trials, 95 % interval from resampled trials. Stimulated: "
        f"pulsed within {STIMULATED_WITHIN_S:g} s before; in contact: a neighbour's marker within "
        f"{CLOSE_DISTANCE_M * 100:g} cm; outcomes within {STIMULATED_WITHIN_S:g} s of the pulse.",
        "",
        "| measure | " + " | ".join(names) + " |",
        "|---|" + "---:|" * len(names),
    ]

    def row(label: str, cells: list[str]) -> None:
        lines.append(f"| {label} | " + " | ".join(cells) + " |")

    row("trials", [str(len(by_algorithm[a])) for a in names])
    states = ("neither stimulated", "one stimulated", "both stimulated")
    for field, what in (("close", "markers under 6 cm"), ("overlapping", "bodies overlapping")):
        for s, state in enumerate(states):
            row(
                f"entanglements per trial, {what}: {state}",
                [
                    _per_trial([getattr(c, field)[s] for c in by_algorithm[a] if getattr(c, field)])
                    for a in names
                ],
            )
    row(
        "pulses to followers per trial",
        [_per_trial([c.follower_pulses for c in by_algorithm[a]]) for a in names],
    )
    contact = {a: np.array([sum(c.contact.values()) for c in by_algorithm[a]]) for a in names}
    pulses = {a: np.array([c.follower_pulses for c in by_algorithm[a]]) for a in names}
    row("share of them in contact", [_pooled(contact[a], pulses[a]) for a in names])
    row("pulses in contact per trial", [_per_trial(contact[a]) for a in names])
    for o in OUTCOMES:
        row(
            f"pulses in contact: {o}",
            [_pooled(np.array([c.contact[o] for c in by_algorithm[a]]), contact[a]) for a in names],
        )
    if "tgi" in by_algorithm and "boids" in by_algorithm:
        lines += ["", "## What the paper's safety finding asks (TGI / BOIDS under 0.15)", ""]
        lines += [
            "| entanglements | TGI / BOIDS, all | TGI's with a stimulated cyborg / BOIDS' all "
            "| TGI's of two free insects / BOIDS' all |",
            "|---|---:|---:|---:|",
        ]
        for field, what in (("close", "markers under 6 cm"), ("overlapping", "bodies overlapping")):
            tgi = np.array([getattr(c, field) for c in by_algorithm["tgi"] if getattr(c, field)])
            boids = np.array(
                [getattr(c, field) for c in by_algorithm["boids"] if getattr(c, field)]
            )
            if not len(tgi) or not len(boids):
                continue
            b = boids.sum(axis=1).mean()
            lines.append(
                f"| {what} | {_ratio(tgi.sum(axis=1).mean(), b)} | "
                f"{_ratio(tgi[:, 1:].sum(axis=1).mean(), b)} | {_ratio(tgi[:, 0].mean(), b)} |"
            )
    return "\n".join(lines) + "\n"


def _write(runs: list[RunData], made_by: str, out: Path) -> None:
    by_algorithm: dict[str, list[Causes]] = {}
    for run in runs:
        by_algorithm.setdefault(run.algorithm, []).append(causes(run))
    out.mkdir(parents=True, exist_ok=True)
    page = causes_markdown(by_algorithm, made_by)
    (out / "causes.md").write_text(page)
    (out / "causes.json").write_text(
        json.dumps(
            {
                "made_by": {"command": made_by, "commit": commit()},
                "algorithms": {a: [c._asdict() for c in cs] for a, cs in by_algorithm.items()},
            },
            indent=1,
        )
        + "\n"
    )
    print(page)


def main(argv: list[str] | None = None) -> int:
    """Measure the runs; the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="entanglement_causes", description=__doc__.split("\n\n")[0])
    ap.add_argument("bags", nargs="*", metavar="BAG")
    ap.add_argument("--out", type=Path, required=True, help="directory for causes.md and .json")
    ap.add_argument(
        "--batch", type=Path, metavar="DIR", help="instead of bags: a batch's output, run again"
    )
    ap.add_argument("--jobs", type=int, default=2, help="with --batch: local workers")
    args = ap.parse_args(argv)
    if bool(args.bags) == bool(args.batch):
        ap.error("give the bags, or --batch DIR, not both")
    made_by = " ".join(["entanglement_causes", *argv])

    def body() -> None:
        if args.batch:
            runs = reproduced(args.batch, args.jobs, "entanglement_causes --batch").runs
        else:
            try:
                runs = [run_from_bag(Bag(p), None, None, None) for p in args.bags]
            except ValueError as exc:
                raise InputError(str(exc)) from exc
        if not any(len(r.times) > 1 for r in runs):
            raise InputError("the runs hold no swarm states: record /swarm/state")
        _write(runs, made_by, args.out)

    return run_cli("entanglement_causes", body, ERRORS)


if __name__ == "__main__":
    sys.exit(main())
