"""The fit closed on simulated trials (#39): a batch's own trials fitted as a lab's bags are, the
batch run again with the fitted profile, and each measure of the paper's comparison set beside
the original trials' spread.

    fit_model --batch BATCH_DIR --out DIR [--jobs J]

``BATCH_DIR`` is a batch's output; its ``summary.json`` names the command that made it. Its trials
are run again here (headless, the same seeds): each one's metrics must equal the committed ones,
or the batch no longer reproduces at this commit and there is nothing to validate. Their records
(every cyborg's state every 0.1 s and every pulse applied: what a bag's ``/swarm/state`` and
``/radio/applied`` hold) are fitted by :func:`~swarm_experiment.model_fit.fit_runs`, the fit
``fit_model`` makes of bags, and written as ``fit_model`` writes it (``DIR/arena_sim_lab.yaml``,
``DIR/fit.md``). The batch then runs again with ``--model DIR/arena_sim_lab.yaml`` into
``DIR/batch/``, and ``DIR/validation.md`` holds, per algorithm, each measure the comparison's rows
use and the gathered share: the original trials' mean and standard deviation, the fitted
profile's, and whether the prediction matches (:data:`ACCEPTANCE`).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from arena_sim.arena import load_arena
from arena_sim.model import InsectModel
from arena_sim.world import DEFAULTS as ARENA_SIM_DEFAULTS
from cyborg_common.parameter import from_values

from . import batch
from .comparison import ROWS, _level, _values
from .fit_model import write_fit
from .metrics import measure
from .model_fit import fit_runs
from .provenance import commit
from .reproduced import reproduced
from .summary import BatchSummary

__all__ = ["ACCEPTANCE", "matches", "validate", "validation_markdown"]

ACCEPTANCE = (
    "a prediction matches when the fitted profile's mean over its trials lies within the original "
    "trials' mean +- one standard deviation (the spread of one trial about the batch's mean); "
    "the gathered share as the mean of each trial's 0 or 1"
)
GATHERED = "gathered"  # the per-trial 0/1 behind the summary's gathered_fraction


def _per_trial(summary: BatchSummary, algorithm: str, key: str) -> np.ndarray:
    """Each trial's value of ``key`` (the gathered share: 1 for a trial that gathered, else 0)."""
    if key == GATHERED:
        runs = summary["algorithms"][algorithm]["runs"]
        return np.array([measure(r, "time_to_gathered_s") is not None for r in runs], dtype=float)
    return _values(summary, algorithm, key)


def matches(original: np.ndarray, predicted: np.ndarray) -> bool | None:
    """:data:`ACCEPTANCE` for one measure; None where either side has no trial with it."""
    if not len(original) or not len(predicted):
        return None
    return bool(abs(predicted.mean() - original.mean()) <= original.std() + 1e-12)


def _measures() -> dict[str, list[str]]:
    """Each algorithm's measures in the comparison's rows, in their order, then the gathered."""
    out: dict[str, list[str]] = {}
    for row in ROWS:
        for algorithm, key in ((row.a, row.measure), (row.b, row.measure_b)):
            if key not in out.setdefault(algorithm, []):
                out[algorithm].append(key)
    for keys in out.values():
        keys.append(GATHERED)
    return out


def _counted(v: np.ndarray) -> str:
    """The comparison's mean +- sd, with the trials it is over."""
    return f"{_level(v)} ({len(v)})" if len(v) else _level(v)


def validation_markdown(
    original: BatchSummary, predicted: BatchSummary, made_by: str, fitted: int
) -> str:
    """The page: each measure of each algorithm, original beside predicted, and the verdicts."""
    lines = [
        "# The fit closed on simulated trials",
        "",
        f"Made by `{made_by}` at {commit()}: the trials of `{original['made_by']['command']}` "
        f"fitted ({fitted} model values determined, [fit.md](fit.md)), then run again with the "
        f"fitted profile ([batch/summary.md](batch/summary.md)). Acceptance: {ACCEPTANCE}.",
        "",
        "| algorithm | measure | original trials | fitted profile | matches |",
        "|---|---|---|---|---|",
    ]
    verdicts: list[bool] = []
    for algorithm, keys in _measures().items():
        if algorithm not in original["algorithms"]:
            continue
        for key in keys:
            a = _per_trial(original, algorithm, key)
            b = _per_trial(predicted, algorithm, key)
            verdict = matches(a, b)
            if verdict is not None:
                verdicts.append(verdict)
            shown = "-" if verdict is None else ("yes" if verdict else "**no**")
            lines.append(f"| {algorithm} | `{key}` | {_counted(a)} | {_counted(b)} | {shown} |")
    lines += ["", f"{sum(verdicts)} of {len(verdicts)} predictions match.", ""]
    return "\n".join(lines)


def validate(batch_dir: Path, out: Path, jobs: int, argv: list[str]) -> None:
    """Fit ``batch_dir``'s trials, rerun the batch with the fit, write ``out``'s pages."""
    original, words, arenas, runs = reproduced(batch_dir, jobs, "fit_model --batch")
    default = from_values(InsectModel, ARENA_SIM_DEFAULTS.load())
    arena = load_arena(arenas[0]) if len(set(arenas)) == 1 else None
    made_by = " ".join(["fit_model", *argv])
    fit = fit_runs(runs, default, arena)
    profile = write_fit(fit, default, arena, made_by, out)
    batch_out = out / "batch"
    # the batch's own command, with the profile, into batch_out (argparse takes the last --out)
    batch.main([*words[1:], "--model", str(profile), "--jobs", str(jobs), "--out", str(batch_out)])
    predicted: BatchSummary = json.loads((batch_out / "summary.json").read_text())
    fitted = sum(v.value is not None for v in fit.values)
    page = validation_markdown(original, predicted, made_by, fitted)
    (out / "validation.md").write_text(page)
    print(page)
