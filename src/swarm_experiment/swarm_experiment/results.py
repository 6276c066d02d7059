"""results: docs/results.md, generated from the results in docs/ (and, asked to, regenerated).

    python -m swarm_experiment.results [--docs docs] [--run NAME ...|--run all]

Every result is one command writing one directory of docs/ (:data:`RESULTS`); this page
includes each directory's summary as it was generated, with the hand-written reading of it from
``docs/notes/NAME.md`` (prose that says why, no retyped figures), so no figure is typed twice.
The cohesion issue's aims, checked on those summaries (:data:`AIMS`), go into this page and
into the README's aims block. ``--run`` first reruns the named results' commands
(``scripts/reproduce.sh`` is this with ``--run all``). ``src/swarm_experiment/test/test_results.py``
checks that the page and the README's block are what this writes and that each summary's
tables are what its ``summary.json`` gives.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

from .rendering import cell
from .summary import SHARES, BatchSummary

__all__ = ["AIMS", "RESULTS", "Aim", "Result", "aims", "main", "readme_with_aims", "render"]

ROOT = Path(__file__).resolve().parents[3]


class Result(NamedTuple):
    """One result: its directory under docs/, title, the command that writes it, its page."""

    name: str
    title: str
    command: str
    page: str = "summary.md"


RESULTS = (
    Result(
        "calibration",
        "The tracker's calibration",
        "scripts/calibrate.sh --apply",
        "calibration.md",
    ),
    Result(
        "comparison",
        "The paper's comparison, predicted",
        "scripts/batch.sh --trials 10 --algorithms tgi,boids,individual --out docs/comparison",
    ),
    Result(
        "shipped_arenas",
        "The shipped arenas",
        "scripts/batch.sh --trials 10 --algorithms tgi,boids,individual "
        "--arenas open_field,dense_obstacles --out docs/shipped_arenas",
    ),
    Result(
        "arenas",
        "Arrival across generated arenas",
        "scripts/batch.sh --trials 3 --algorithms tgi,boids,individual --arenas random:1-20 "
        "--out docs/arenas",
    ),
    Result(
        "cohesion",
        "Beyond the paper: TGI with the relay cohesion rule, on the paper arena",
        "scripts/batch.sh --trials 10 --algorithms tgi,tgi_relay --out docs/cohesion",
    ),
    Result(
        "cohesion_arenas",
        "Beyond the paper: the relay cohesion rule across generated arenas",
        "scripts/batch.sh --trials 3 --algorithms tgi,tgi_relay --arenas random:1-20 "
        "--out docs/cohesion_arenas",
    ),
    Result(
        "gather",
        "Beyond the paper: TGI with the gather rule, on the paper arena",
        "scripts/batch.sh --trials 10 --algorithms tgi,tgi_relay,tgi_gather --out docs/gather",
    ),
    Result(
        "gather_arenas",
        "Beyond the paper: the gather rule across generated arenas",
        "scripts/batch.sh --trials 3 --algorithms tgi_gather --arenas random:1-20 "
        "--out docs/gather_arenas",
    ),
    Result(
        "gather_heldout",
        "Beyond the paper: the gather rule on arenas it was not designed on",
        "scripts/batch.sh --trials 1 --algorithms tgi,tgi_gather --arenas random:41-60 "
        "--out docs/gather_heldout",
    ),
    Result(
        "onboard",
        "Onboard sensing: the paper's proposed IMU + UWB",
        "scripts/batch.sh --trials 10 --algorithms tgi --sensing mocap,onboard --out docs/onboard",
    ),
    Result(
        "onboard_sweep",
        "Onboard sensing: where it stops working",
        "scripts/batch.sh --trials 5 --algorithms tgi --sensing onboard "
        "--sweep uwb.range_noise=0.05,0.1,0.2,0.4,0.8 "
        "--sweep uwb.range_limit=1.5,2.0,2.5,3.5,5.0 --out docs/onboard_sweep",
    ),
    Result(
        "fit_validation",
        "A lab's fit, closed on simulated trials: the comparison's trials fitted and run again",
        "scripts/fit_model.sh --batch docs/comparison --out docs/fit_validation",
        "validation.md",
    ),
    Result(
        "sensitivity",
        "Which behaviours decide the findings: Morris screening of the insect model",
        "scripts/sensitivity.sh --trajectories 4 --seeds 2 --out docs/sensitivity",
        "morris.md",
    ),
    Result(
        "entanglement_causes",
        "What precedes an entanglement: the comparison's trials against the paper's two claims",
        "scripts/entanglement_causes.sh --batch docs/comparison --out docs/entanglement_causes",
        "causes.md",
    ),
    Result(
        "paper_fit_simulated",
        "The declared fit's method, checked first on a simulated paper of known values",
        "scripts/paper_fit.sh --simulated --out docs/paper_fit_simulated",
        "fit.md",
    ),
    Result(
        "paper_fit",
        "The insect model calibrated on the paper's figures (the declared fit)",
        "scripts/paper_fit.sh --out docs/paper_fit",
        "fit.md",
    ),
)
"""Every result of docs/, in the order the page shows them."""


class Digest(NamedTuple):
    """One table of the cohesion rules at a glance: for each (result, algorithm) row, figures read
    from that result's summary.json."""

    where: str
    rows: tuple[tuple[str, str], ...]


DIGESTS = (
    Digest(
        "the paper arena, 10 trials",
        (
            ("gather", "tgi"),
            ("gather", "tgi_relay"),
            ("gather", "tgi_gather"),
            ("comparison", "boids"),
            ("comparison", "individual"),
        ),
    ),
    Digest(
        "20 generated arenas x 3 seeds (random:1-20)",
        (
            ("arenas", "tgi"),
            ("cohesion_arenas", "tgi_relay"),
            ("gather_arenas", "tgi_gather"),
            ("arenas", "boids"),
            ("arenas", "individual"),
        ),
    ),
    Digest(
        "20 held-out generated arenas x 1 seed (random:41-60)",
        (("gather_heldout", "tgi"), ("gather_heldout", "tgi_gather")),
    ),
)
"""The cohesion extensions beside paper TGI and the baselines, each on the same trials (same
seeds and arenas, deterministic), as the issue that asked for them lists the measures."""
DIGEST_MEASURES = (
    "gathered_fraction",
    "time_to_gathered_s",
    "autonomy_followers",
    "autonomy_followers_approach",
    "stimulated_time_followers_s",
    "entanglements",
    "time_split_s",
)


class Aim(NamedTuple):
    """One aim the cohesion issue set ``tgi_gather``: its mean ``key`` over the trials of result
    ``result`` against paper TGI's (``tgi``) on the same trials, in result ``reference``. Met
    when it is at least ``least`` (a share of the trials), at most ``below`` under paper TGI's,
    or (``no_higher``) no higher than paper TGI's."""

    what: str
    on: str  # the trials, in words
    result: str
    reference: str
    key: str
    least: float | None = None
    below: float | None = None
    no_higher: bool = False


PAPER_ARENA = "the paper arena, 10 trials"
GENERATED = "random:1-20 x 3 seeds"
AIMS = (
    Aim(
        "the swarm gathered in at least 90 % of the trials",
        GENERATED,
        "gather_arenas",
        "arenas",
        "gathered_fraction",
        least=0.9,
    ),
    Aim(
        "follower autonomy at most 0.05 below paper TGI's",
        PAPER_ARENA,
        "gather",
        "gather",
        "autonomy_followers",
        below=0.05,
    ),
    Aim(
        "entanglements no higher than paper TGI's",
        PAPER_ARENA,
        "gather",
        "gather",
        "entanglements",
        no_higher=True,
    ),
    Aim(
        "entanglements no higher than paper TGI's",
        GENERATED,
        "gather_arenas",
        "arenas",
        "entanglements",
        no_higher=True,
    ),
)
"""The aims of the cohesion issue, each checked on the trials it names."""
AIMS_BEGIN = "<!-- aims: generated by python -m swarm_experiment.results -->"
AIMS_END = "<!-- /aims -->"

DIGEST_BEFORE = "cohesion"  # the first cohesion rule's result: the tables go before it
DIGEST_TITLE = "Beyond the paper at a glance: the cohesion rules beside paper TGI and the baselines"

HEADER = """# Results

What this simulator predicts, beside the paper. Generated by `python -m swarm_experiment.results`
from the directories below (each written by the command named under its title;
`scripts/reproduce.sh [NAME ...]` reruns them and this page). The insect model, its sources and
its assumptions: `src/arena_sim/README.md`; the metrics: `src/swarm_experiment/README.md`.
Earlier results, under earlier models and rules: `docs/history.md`.
"""


def _included(name: str, text: str) -> str:
    """A generated page as a section of this one: its title dropped, headings one level down,
    links into its directory."""
    lines = text.splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[1:]
    body = "\n".join("#" + line if line.startswith("#") else line for line in lines)
    return re.sub(r"\]\((?![a-z]+:|/)([^)]+)\)", rf"]({name}/\1)", body).strip()


def _notes(docs: Path, name: str) -> list[str]:
    """The hand-written reading ``docs/notes/NAME.md`` and a blank line, or nothing."""
    notes = docs / "notes" / f"{name}.md"
    return [notes.read_text().strip(), ""] if notes.exists() else []


def _summary(docs: Path, name: str, algorithm: str) -> BatchSummary | None:
    """Result ``name``'s summary, if it is generated and holds ``algorithm``."""
    path = docs / name / "summary.json"
    summary: BatchSummary | None = json.loads(path.read_text()) if path.exists() else None
    return summary if summary is not None and algorithm in summary["algorithms"] else None


def digest(docs: Path) -> str:
    """The :data:`DIGESTS` tables from the summaries ``docs`` holds (a row whose result is not
    generated yet says so)."""
    head = "| rule | from | " + " | ".join(DIGEST_MEASURES) + " |"
    lines = []
    for table in DIGESTS:
        lines += [f"On {table.where}:", "", head, "|---|---|" + "---:|" * len(DIGEST_MEASURES)]
        for name, algorithm in table.rows:
            summary = _summary(docs, name, algorithm)
            if summary is None:
                cells = ["not generated yet"] + [""] * (len(DIGEST_MEASURES) - 1)
            else:
                cells = [cell(summary, algorithm, key) for key in DIGEST_MEASURES]
            lines.append(f"| {algorithm} | `docs/{name}` | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines).rstrip()


def _figure(value: float, key: str, trials: int) -> str:
    """A mean over ``trials`` as the aims table shows it: a share of the trials with its count."""
    if key in SHARES:
        return f"{value:.0%} ({round(value * trials)} of {trials})"
    return f"{value:.3g}"


def _verdict(aim: Aim, value: float, reference: float, trials: int) -> str:
    """Whether ``value`` meets ``aim`` beside paper TGI's ``reference``, and if not by how much."""
    if aim.least is not None:
        missing = math.ceil(aim.least * trials - 1e-9) - round(value * trials)
        return "yes" if missing <= 0 else f"no: {missing} trials short"
    if aim.no_higher:
        over = value - reference
        return "yes" if over <= 0 else f"no: {over:.3g} over"
    short = reference - (aim.below or 0.0) - value
    return "yes" if short <= 0 else f"no: {short:.2g} short"


def aims(docs: Path) -> str:
    """The :data:`AIMS` table from the summaries ``docs`` holds (an aim whose results are not
    generated yet says so)."""
    lines = ["| aim | on | tgi_gather | paper TGI | met |", "|---|---|---:|---:|---|"]
    for aim in AIMS:
        ours, theirs = (
            _summary(docs, aim.result, "tgi_gather"),
            _summary(docs, aim.reference, "tgi"),
        )
        on = f"{aim.on} (`docs/{aim.result}`)"
        value = None if ours is None else ours["algorithms"]["tgi_gather"]["mean"].get(aim.key)
        reference = None if theirs is None else theirs["algorithms"]["tgi"]["mean"].get(aim.key)
        if ours is None or theirs is None or value is None or reference is None:
            lines.append(f"| {aim.what} | {on} | not generated yet | | |")
            continue
        trials = len(ours["algorithms"]["tgi_gather"]["runs"])
        paper_trials = len(theirs["algorithms"]["tgi"]["runs"])
        lines.append(
            f"| {aim.what} | {on} | {_figure(value, aim.key, trials)} | "
            f"{_figure(reference, aim.key, paper_trials)} | "
            f"{_verdict(aim, value, reference, trials)} |"
        )
    return "\n".join(lines)


def readme_with_aims(readme: str, docs: Path) -> str:
    """``readme`` with its block between :data:`AIMS_BEGIN` and :data:`AIMS_END` made the
    :func:`aims` table of ``docs``."""
    if readme.count(AIMS_BEGIN) != 1 or readme.count(AIMS_END) != 1:
        raise ValueError(f"README.md needs one {AIMS_BEGIN} ... {AIMS_END} block")
    head, rest = readme.split(AIMS_BEGIN)
    _, tail = rest.split(AIMS_END)
    return f"{head}{AIMS_BEGIN}\n{aims(docs)}\n{AIMS_END}{tail}"


def render(docs: Path) -> str:
    """The results page from what ``docs`` holds now."""
    parts = [HEADER]
    for result in RESULTS:
        if result.name == DIGEST_BEFORE:
            parts += [f"## {DIGEST_TITLE}", "", *_notes(docs, "digest"), aims(docs), ""]
            parts += [digest(docs), ""]
        parts += [f"## {result.title}", "", f"`{result.command}`", "", *_notes(docs, result.name)]
        page = docs / result.name / result.page
        if page.exists():
            parts += [_included(result.name, page.read_text()), ""]
        else:
            parts += ["Not generated under the current model yet: run the command above.", ""]
    return "\n".join(parts).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    """Rerun the results asked for, then write the page; the exit code."""
    ap = argparse.ArgumentParser(prog="results", description=__doc__.split("\n\n")[0])
    ap.add_argument("--docs", type=Path, default=ROOT / "docs")
    names = [r.name for r in RESULTS]
    ap.add_argument("--run", nargs="+", choices=[*names, "all"], default=[], metavar="NAME")
    args = ap.parse_args(argv)
    chosen = names if "all" in args.run else args.run
    for result in RESULTS:
        if result.name in chosen:
            print(f"results: {result.command}", flush=True)
            done = subprocess.run(shlex.split(result.command), cwd=ROOT)
            if done.returncode != 0:
                print(f"results: {result.name} failed (exit {done.returncode})", file=sys.stderr)
                return done.returncode
    page = args.docs / "results.md"
    page.write_text(render(args.docs))
    print(f"results: {page}")
    readme = args.docs.parent / "README.md"
    if readme.exists():
        readme.write_text(readme_with_aims(readme.read_text(), args.docs))
        print(f"results: {readme} (the cohesion aims)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
