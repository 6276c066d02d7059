"""paper_fit: the declared calibration of the insect model on the paper's figures (#38 item 4).

    paper_fit [--declaration FILE] [--simulated] [--evaluations N] [--jobs J]
              [--scheduler tcp://HOST:PORT] --out DIR
    paper_fit --held-out BATCH [--beside BATCH] --out DIR

The declaration fixes what may move, what is aimed at and when a profile is accepted; this module
is its method: optuna's TPE sampler over the chosen parameters' ranges, minimising the declared
discrepancy, the sum over the targets of (miss / tolerance)^2. TPE needs no likelihood and few
evaluations, and each evaluation here is a batch of trials. Every finished evaluation is
appended to an optuna journal file as it ends, so a killed search, or the next session on
another machine, goes on from the stored ones (its sampler then draws afresh: a resumed search
explores on from the same evaluations, not along the same draws).

Before it is pointed at the paper it must recover known values from a simulated "paper": a
profile chosen inside the ranges, its own figures taken as the targets
(``src/swarm_experiment/test/test_paper_fit.py`` does so on a toy model; ``--simulated`` does
so on the simulator, with the declaration's ``simulated`` profile).

The command moves the parameters the declaration's rule picks from the screening's ranking
(``docs/sensitivity/morris.json``), within their ``config/model_space.yaml`` ranges; each
evaluation is a batch of the declared seeds on the declared arena, on one Dask cluster for the
whole search. It writes DIR/fit.json (every evaluation), DIR/fit.md and DIR/corner.png (every
evaluation in each pair of parameters; the accepted ones, those with every target within its
tolerance, stand for the posterior), and, when the best evaluation is accepted, the profile the
declaration names (``config/arena_sim_paper_fit.yaml``, for ``--model paper_fit``). With
``--held-out`` it reads a batch run with that profile and writes DIR/held_out.md: each held-out
finding, reproduced or not, beside the sourced default's batch.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import optuna
import yaml
from optuna.storages import JournalStorage
from optuna.storages.journal import JournalFileBackend

from arena_sim.model import InsectModel
from arena_sim.model_profile import profile_yaml
from arena_sim.model_space import Dimension, load_model_space
from arena_sim.world import DEFAULTS as ARENA_SIM_DEFAULTS
from cyborg_common.cli import EXIT_OK
from cyborg_common.config import config_dir
from cyborg_common.parameter import from_values

from .comparison import ROWS, finding_holds
from .execution import cluster_of, run_headless
from .metrics import Metrics
from .provenance import commit, trial_code_digest, workspace
from .summary import BatchSummary, summarise
from .trials import Trial

__all__ = [
    "Bound",
    "Evaluation",
    "Found",
    "Target",
    "accepted",
    "batch_figures",
    "chosen_bounds",
    "discrepancy",
    "evaluations",
    "held_out",
    "load_targets",
    "main",
    "search",
]

STUDY = "paper_fit"
FIGURES = "figures"  # the user attribute that keeps an evaluation's figures
SIMULATOR = "simulator"  # the study's: the trial code its evaluations ran on


class Bound(NamedTuple):
    """A parameter the search may move, inside its range."""

    name: str
    low: float
    high: float


class Target(NamedTuple):
    """A figure aimed at, and the miss that still counts as matching it."""

    name: str
    value: float
    tolerance: float
    algorithm: str = ""  # whose batch measures it (a declared target's metric)


class Found(NamedTuple):
    """The best evaluation so far."""

    values: dict[str, float]
    figures: dict[str, float]
    discrepancy: float
    accepted: bool
    evaluations: int  # finished ones, in the store


def load_targets(declared: Mapping[str, object]) -> list[Target]:
    """The targets of a parsed ``config/fit_paper.yaml``, each named by its metric; ValueError
    for one without a metric and its algorithm, a value or a positive tolerance."""
    out = []
    for t in declared.get("targets", []) or []:  # type: ignore[attr-defined]
        name, value, tolerance = t.get("metric"), t.get("value"), t.get("tolerance")
        if (
            not name
            or not t.get("algorithm")
            or not isinstance(value, (int, float))
            or not isinstance(tolerance, (int, float))
        ):
            raise ValueError(f"a target needs a metric, its algorithm, value and tolerance: {t}")
        if tolerance <= 0:
            raise ValueError(f"target {name}: its tolerance must be positive")
        out.append(Target(str(name), float(value), float(tolerance), str(t["algorithm"])))
    return out


def discrepancy(figures: Mapping[str, float], targets: Sequence[Target]) -> float:
    """The declared discrepancy: the sum of (miss / tolerance)^2 over the targets (inf when a
    figure is missing or not finite)."""
    total = 0.0
    for t in targets:
        value = figures.get(t.name)
        if value is None or value != value or abs(value) == float("inf"):
            return float("inf")
        total += ((value - t.value) / t.tolerance) ** 2
    return total


def accepted(figures: Mapping[str, float], targets: Sequence[Target]) -> bool:
    """The declared acceptance: every target within its tolerance."""
    return discrepancy(figures, targets) < float("inf") and all(
        abs(figures[t.name] - t.value) <= t.tolerance for t in targets
    )


def search(
    evaluate: Callable[[dict[str, float]], Mapping[str, float]],
    bounds: Sequence[Bound],
    targets: Sequence[Target],
    evaluations: int,
    store: Path,
    seed: int = 1,
    simulator: str = "",
) -> Found:
    """Run ``evaluate`` (parameter values -> figures) until ``store`` holds ``evaluations``
    finished ones, and the best of them. An evaluation that raises is stored as failed and the
    search goes on. ``simulator`` names the code the evaluations run on (the trial code's
    digest): a store made by another is refused, so no search mixes two simulators' figures; one
    that names none yet takes this one's."""
    if not bounds or not targets or evaluations < 1:
        raise ValueError("a search needs parameters, targets and at least one evaluation")
    for b in bounds:
        if not b.low < b.high:
            raise ValueError(f"{b.name}: its range must have low < high")
    optuna.logging.set_verbosity(logging.WARNING)
    store.parent.mkdir(parents=True, exist_ok=True)
    storage = JournalStorage(JournalFileBackend(str(store)))
    sampler = optuna.samplers.TPESampler(seed=seed)
    try:  # a stored search is loaded, not created again (that would append to its store)
        study = optuna.load_study(study_name=STUDY, storage=storage, sampler=sampler)
    except KeyError:
        study = optuna.create_study(
            study_name=STUDY, storage=storage, sampler=sampler, direction="minimize"
        )
    made_by = study.user_attrs.get(SIMULATOR)
    if made_by is None:
        study.set_user_attr(SIMULATOR, simulator)
    elif made_by != simulator:
        raise ValueError(
            f"{store} holds evaluations made by other trial code ({made_by}, here {simulator}); "
            "give another --out, or remove it to start again"
        )

    def objective(trial: optuna.Trial) -> float:
        values = {b.name: trial.suggest_float(b.name, b.low, b.high) for b in bounds}
        figures = {k: float(v) for k, v in evaluate(values).items()}
        trial.set_user_attr(FIGURES, figures)
        return discrepancy(figures, targets)

    def counted(state: optuna.trial.TrialState = optuna.trial.TrialState.COMPLETE) -> int:
        return len(study.get_trials(deepcopy=False, states=(state,)))

    failed_before = counted(optuna.trial.TrialState.FAIL)
    # as many failures this time as evaluations asked for end the search
    while (left := evaluations - counted()) > 0 and (
        counted(optuna.trial.TrialState.FAIL) - failed_before < evaluations
    ):
        study.optimize(objective, n_trials=left, catch=(Exception,))
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < evaluations:
        raise RuntimeError(f"{len(done)} of {evaluations} evaluations finished, the rest failed")
    best = min(done, key=lambda t: t.value if t.value is not None else float("inf"))
    figures = dict(best.user_attrs[FIGURES])
    return Found(
        dict(best.params),
        figures,
        float(best.value if best.value is not None else float("inf")),
        accepted(figures, targets),
        len(done),
    )


class Evaluation(NamedTuple):
    """One finished evaluation of a search's store."""

    values: dict[str, float]
    figures: dict[str, float]
    discrepancy: float


def evaluations(store: Path) -> list[Evaluation]:
    """The finished evaluations of the search stored at ``store``, in the order they ran."""
    study = optuna.load_study(
        study_name=STUDY, storage=JournalStorage(JournalFileBackend(str(store)))
    )
    return [
        Evaluation(dict(t.params), dict(t.user_attrs[FIGURES]), float(t.value))
        for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
        if t.value is not None
    ]


def chosen_bounds(
    parameters: Mapping[str, Any],
    ranking: Mapping[str, Mapping[str, Mapping[str, float]]],
    space: Mapping[str, Dimension],
    targets: Sequence[Target],
) -> list[Bound]:
    """What the declaration's ``parameters`` let the search move: for each target the screening
    measured (``ranking``: mu* by output and parameter, as morris.json keeps it), its
    ``per_target`` parameters of the declared kinds with the largest mu*, in their model-space
    ranges; ValueError for another rule, or when no target was screened."""
    if parameters.get("rule") != "top_mu_star":
        raise ValueError(f"unknown parameter rule {parameters.get('rule')!r} (top_mu_star)")
    per_target, kinds = int(parameters["per_target"]), set(parameters["kinds"])
    names: list[str] = []
    for target in targets:
        ranked = sorted(
            (n for n in ranking.get(target.name, {}) if space[n].kind in kinds),
            key=lambda n: -ranking[target.name][n]["mu_star"],
        )
        names += [n for n in ranked[:per_target] if n not in names]
    if not names:
        raise ValueError("no target is an output of the screening: nothing to move")
    return [Bound(n, space[n].low, space[n].high) for n in names]


def batch_figures(
    measured: Mapping[str, str],
    seeds: Sequence[int],
    arena: str,
    duration: float,
    scheduler: str | None,
) -> Callable[[Mapping[str, float]], dict[str, float]]:
    """An evaluation: model values -> each ``measured`` metric's mean over a batch of its
    algorithm (metric -> algorithm) on ``seeds``, run on ``scheduler`` (None: in this process);
    NaN where no trial has the metric."""
    algorithms = sorted(set(measured.values()))

    def evaluate(values: Mapping[str, float]) -> dict[str, float]:
        profile = tuple((f"model.{n}", float(v)) for n, v in sorted(values.items()))
        trials = [Trial(a, s, arena, duration, profile=profile) for a in algorithms for s in seeds]
        done = {trial: metrics for trial, metrics, _ in run_headless(trials, 0, scheduler)}
        # in the planned order, not the workers': a mean's rounding must not depend on it
        runs: dict[str, list[Metrics]] = {a: [] for a in algorithms}
        for trial in trials:
            runs[trial.algorithm].append(done[trial])
        means = summarise(runs, len(seeds))["algorithms"]  # type: ignore[arg-type]
        return {
            m: math.nan if (v := means[a]["mean"].get(m)) is None else float(v)
            for m, a in measured.items()
        }

    return evaluate


def _holds(condition: Sequence[Any], value: float | None) -> bool | None:
    """Whether a held-out condition holds (:func:`~.comparison.finding_holds`; None: no
    value)."""
    if value is None or not math.isfinite(value):
        return None
    return finding_holds(condition, value)


def held_out(declared: Mapping[str, Any], summary: BatchSummary) -> list[dict[str, Any]]:
    """Each held-out finding with a condition: the batch's figure and whether the finding holds
    in it (None: the batch has no figure for it)."""
    rows = {r.label: r for r in ROWS}
    out = []
    for entry in declared.get("held_out", []):
        if "holds" not in entry:
            continue
        if "comparison_row" in entry:
            value = rows[entry["comparison_row"]].ratio_of(summary)
        else:
            value = summary["algorithms"][entry["algorithm"]]["mean"].get(entry["metric"])
        out.append(
            {
                "what": entry["what"],
                "finding": entry["finding"],
                "value": value,
                "holds": _holds(entry["holds"], value),
            }
        )
    return out


def _shown(value: float | None) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:.3g}"


def fit_markdown(
    bounds: Sequence[Bound],
    targets: Sequence[Target],
    found: Found,
    done: Sequence[Evaluation],
    default: InsectModel,
    made_by: str,
    known: Mapping[str, float] | None,
    profile: Path | None,
    declaration: Path,
) -> str:
    """The fit's page: what moved, what it aimed at, the best evaluation and the accepted span."""
    kept = [e for e in done if accepted(e.figures, targets)]
    spans = {b.name: [e.values[b.name] for e in kept] for b in bounds}
    title = "a simulated paper (the method's check)" if known else "the paper's figures"
    lines = [
        f"# The declared calibration on {title}",
        "",
        f"`{made_by}` at commit {commit()}, declared in `{declaration.name}`: "
        f"{found.evaluations} evaluations, {len(kept)} accepted (every target within its "
        "tolerance). The accepted evaluations stand for the posterior: their span of each "
        "parameter is what the targets allow of it (their density follows the search's "
        "sampling, not a posterior density); a span over most of the range means the targets "
        "do not determine that parameter.",
        "",
        "| target | aimed at | tolerance | best evaluation |",
        "|---|---:|---:|---:|",
        *(
            f"| {t.name} | {t.value:.3g} | {t.tolerance:g} | {_shown(found.figures.get(t.name))} |"
            for t in targets
        ),
        "",
        "| parameter | range | default | "
        + ("known | " if known else "")
        + "best | accepted span | its share of the range |",
        "|---|---|---:|" + ("---:|" if known else "") + "---:|---|---:|",
    ]
    for b in bounds:
        span = spans[b.name]
        shown = f"{min(span):.3g} to {max(span):.3g}" if span else "none accepted"
        share = f"{(max(span) - min(span)) / (b.high - b.low):.0%}" if span else "-"
        beside = f" {known[b.name]:.3g} |" if known else ""
        lines.append(
            f"| {b.name} | {b.low:g} to {b.high:g} | {getattr(default, b.name):g} |{beside} "
            f"{found.values[b.name]:.3g} | {shown} | {share} |"
        )
    lines.append("")
    if known:
        inside = [n for n, span in spans.items() if span and min(span) <= known[n] <= max(span)]
        lines.append(
            f"The known profile's figures were {'matched' if found.accepted else 'not matched'}; "
            f"its value lies inside the accepted span for {len(inside)} of {len(bounds)} "
            f"parameters ({', '.join(inside) or 'none'})."
        )
    elif profile is not None:
        lines.append(
            f"Accepted: the best evaluation is the profile `{profile.name}` (`--model paper_fit`)."
        )
    else:
        lines.append(
            "Not accepted: no evaluation had every target within its tolerance, so no "
            "profile was written."
        )
    return "\n".join([*lines, "", "![every evaluation](corner.png)", ""])


def corner(
    bounds: Sequence[Bound],
    targets: Sequence[Target],
    done: Sequence[Evaluation],
    out: Path,
    known: Mapping[str, float] | None,
) -> None:
    """Every evaluation in each pair of parameters, coloured by its discrepancy, the accepted
    ones ringed; on the diagonal the accepted values' histogram (the known profile marked)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(bounds)
    fig, axes = plt.subplots(n, n, figsize=(2.2 * n, 2.2 * n), squeeze=False)
    values = np.array([[e.values[b.name] for b in bounds] for e in done]).reshape(-1, n)
    miss = np.log10(1.0 + np.array([e.discrepancy for e in done]))
    ok = np.array([accepted(e.figures, targets) for e in done], dtype=bool)
    for i, bi in enumerate(bounds):
        for j, bj in enumerate(bounds):
            ax = axes[i][j]
            if j > i:
                ax.axis("off")
                continue
            if i == j:
                ax.hist(values[ok, i], bins=10, range=(bi.low, bi.high), color="tab:green")
                if known:
                    ax.axvline(known[bi.name], color="black")
            else:
                ax.scatter(values[:, j], values[:, i], c=miss, s=8, cmap="viridis_r")
                ax.scatter(
                    values[ok, j], values[ok, i], s=30, facecolors="none", edgecolors="tab:red"
                )
                if known:
                    ax.plot(known[bj.name], known[bi.name], "k+", markersize=10)
                ax.set_ylim(bi.low, bi.high)
            ax.set_xlim(bj.low, bj.high)
            ax.tick_params(labelsize=6)
            if i == n - 1:
                ax.set_xlabel(bj.name, fontsize=7)
            if j == 0 and i:
                ax.set_ylabel(bi.name, fontsize=7)
    fig.suptitle("every evaluation (colour: log10(1 + discrepancy)); accepted ringed", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def held_out_markdown(
    checked: Sequence[dict[str, Any]], beside: Sequence[dict[str, Any]], made_by: str
) -> str:
    """The posterior-predictive check at the profile: each held-out finding, as it comes out."""
    lines = [
        "# The fitted profile's predictions of what the fit never saw",
        "",
        f"`{made_by}` at commit {commit()}: each held-out finding of `config/fit_paper.yaml` in a "
        "batch run with the fitted profile, beside the sourced default's batch. None was fitted.",
        "",
        "| held-out finding | paper | sourced default | fitted profile | holds |",
        "|---|---|---:|---:|---|",
    ]
    for c, b in zip(checked, beside, strict=True):
        holds = {True: "yes", False: "no", None: "n/a"}[c["holds"]]
        lines.append(
            f"| {c['what']} | {c['finding']} | {_shown(b['value'])} | {_shown(c['value'])} "
            f"| {holds} |"
        )
    return "\n".join([*lines, ""])


def _declared(path: Path) -> dict[str, Any]:
    try:
        declared = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot read the declaration {path}: {exc}") from exc
    if not isinstance(declared, dict):
        raise ValueError(f"{path} is not a declaration")
    return declared


def _summary(batch: Path) -> BatchSummary:
    try:
        summary: BatchSummary = json.loads((batch / "summary.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"{batch} holds no batch summary: {exc}") from exc
    return summary


def run_fit(declared: Mapping[str, Any], args: argparse.Namespace, made_by: str) -> int:
    """The search (or the simulated paper's), its page and, when accepted, the profile."""
    default = from_values(InsectModel, ARENA_SIM_DEFAULTS.load())
    targets = load_targets(declared)
    ranking = json.loads((workspace() / declared["parameters"]["screening"]).read_text())["indices"]
    bounds = chosen_bounds(declared["parameters"], ranking, load_model_space(default), targets)
    method = declared["method"]
    measured = {t.name: t.algorithm for t in targets}
    args.out.mkdir(parents=True, exist_ok=True)
    with cluster_of(args.jobs, args.scheduler) as address:
        evaluate = batch_figures(
            measured, list(method["seeds"]), method["arena"], float(method["duration"]), address
        )
        known = None
        evaluations_asked = args.evaluations or int(method["trials"])
        if args.simulated:
            at = float(declared["simulated"]["at"])
            known = {b.name: b.low + at * (b.high - b.low) for b in bounds}
            kept = args.out / "simulated_paper.json"
            stored = json.loads(kept.read_text()) if kept.exists() else {}
            if stored.get("values") == known:
                figures = stored["figures"]
            else:
                figures = evaluate(known)
                kept.write_text(json.dumps({"values": known, "figures": figures}, indent=1) + "\n")
            targets = [t._replace(value=figures[t.name]) for t in targets]
            evaluations_asked = args.evaluations or int(declared["simulated"]["trials"])
        found = search(
            evaluate,
            bounds,
            targets,
            evaluations_asked,
            args.out / "fit.journal",
            simulator=trial_code_digest(),
        )
    done = evaluations(args.out / "fit.journal")
    profile = None
    if found.accepted and not args.simulated:
        profile = workspace() / declared["profile"]
        comments = {
            f"model.{n}": f"fitted by paper_fit (config/fit_paper.yaml); default "
            f"{getattr(default, n):g}"
            for n in found.values
        }
        header = f"# {made_by}, at {commit()}: the declared fit's accepted profile (fit.md)\n"
        profile.write_text(
            header + profile_yaml({f"model.{n}": v for n, v in found.values.items()}, comments)
        )
    (args.out / "fit.json").write_text(
        json.dumps(
            {
                "made_by": made_by,
                "bounds": [b._asdict() for b in bounds],
                "targets": [t._asdict() for t in targets],
                "known": known,
                "best": found._asdict(),
                "evaluations": [e._asdict() for e in done],
            },
            indent=1,
        )
        + "\n"
    )
    (args.out / "fit.md").write_text(
        fit_markdown(
            bounds, targets, found, done, default, made_by, known, profile, args.declaration
        )
    )
    corner(bounds, targets, done, args.out / "corner.png", known)
    print(
        f"paper_fit: {found.evaluations} evaluations, best discrepancy {found.discrepancy:.3g}, "
        f"{'accepted' if found.accepted else 'not accepted'}; {args.out / 'fit.md'}"
    )
    return EXIT_OK  # not accepted is the fit's outcome, on its page, not the command's failure


def main(argv: list[str] | None = None) -> int:
    """Run the declared fit, or check a fitted profile's batch; the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="paper_fit", description=__doc__.split("\n\n")[0])
    ap.add_argument("--declaration", type=Path, default=config_dir() / "fit_paper.yaml")
    ap.add_argument(
        "--simulated",
        action="store_true",
        help="recover the declaration's simulated paper instead of the paper",
    )
    ap.add_argument("--evaluations", type=int, help="this many (default: the declaration's)")
    ap.add_argument("--jobs", type=int, default=2, help="local workers (0: in this process)")
    ap.add_argument("--scheduler", help="tcp://HOST:PORT of a running Dask cluster")
    ap.add_argument(
        "--held-out",
        type=Path,
        metavar="BATCH",
        help="instead: check the held-out findings in a batch run with the profile",
    )
    ap.add_argument(
        "--beside",
        type=Path,
        default=workspace() / "docs/comparison",
        metavar="BATCH",
        help="with --held-out: the sourced default's batch",
    )
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    made_by = " ".join(["paper_fit", *argv])
    try:
        declared = _declared(args.declaration)
        if args.held_out is None:
            return run_fit(declared, args, made_by)
        checked = held_out(declared, _summary(args.held_out))
        beside = held_out(declared, _summary(args.beside))
    except (ValueError, KeyError) as exc:
        ap.error(str(exc))
    args.out.mkdir(parents=True, exist_ok=True)
    page = held_out_markdown(checked, beside, made_by)
    (args.out / "held_out.md").write_text(page)
    (args.out / "held_out.json").write_text(json.dumps(checked, indent=1) + "\n")
    print(page)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
