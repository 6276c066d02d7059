"""sensitivity: which of the insect model's behaviours decide the paper's findings.

    sensitivity --trajectories R [--seeds S] [--parameters NAME,...] [--arena NAME]
                [--duration S] [--jobs J] [--scheduler tcp://HOST:PORT] [--budget N]
                [--rebase N] --out DIR

Morris screening (SALib's elementary effects) over the ranges of ``config/model_space.yaml``:
R trajectories through the space of every varied model parameter (or those named), each point
a model profile on which TGI, BOIDS and individual control each run the same S seeds (common
random numbers: a profile's effect is not lost in the seeds' noise). The trials are batch
trials (:mod:`swarm_experiment.execution`: the local Dask cluster, or ``--scheduler``), and
each finished one is appended to DIR/morris_samples.jsonl at once, so a killed run, or the next
session on another machine, goes on from the stored ones; ``--budget N`` runs at most N trials
this time. A store made by other trial code is refused, unless ``--rebase N`` reruns N of its
stored trials here and each gives its stored metrics exactly (code made faster, every decision
unchanged): the store is then this code's, the check recorded in it. The analysis uses every
complete trajectory: DIR/morris.json (mu*, its bootstrap
95 % interval, sigma and mu of each parameter for each headline output), DIR/morris.md and a
mu*-sigma figure per output, DIR/morris_<output>.png. From two complete trajectories on, the
``--sobol K`` parameters of largest mu* of each output also get first- and total-order Sobol
indices on a surrogate of the screened profiles, its held-out error beside them
(:mod:`swarm_experiment.surrogate`; DIR/sobol_<output>.png).

The simulator does not know which algorithm drives it; a profile is the same for all three.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from SALib.analyze import morris as morris_analysis
from SALib.sample import morris as morris_sample
from tqdm import tqdm

from arena_sim.model import InsectModel
from arena_sim.model_space import Dimension, load_model_space
from arena_sim.world import DEFAULTS as ARENA_SIM_DEFAULTS
from cyborg_common.parameter import from_values

from .comparison import ALGORITHMS, finding_holds
from .execution import run_headless
from .provenance import commit, trial_code_digest
from .surrogate import fit_surrogate, sobol_indices
from .trials import Trial

__all__ = [
    "OUTPUTS",
    "Design",
    "Reversal",
    "SampleStore",
    "analyse",
    "holding",
    "main",
    "noise_floor",
    "outputs",
    "rebase",
    "reversals",
    "run_design",
    "sobol",
]

LEVELS = 4  # Morris grid levels (SALib's default; p = 4 with a jump of p / (2 (p - 1)))
SAMPLES = "morris_samples.jsonl"
KEPT = (  # the metrics a trial's record keeps: what the outputs are computed from
    "entanglements",
    "entanglements_overlapping",
    "autonomy_followers",
    "stimulated_fraction_followers",
    "time_to_gathered_s",
    "closest_pair_close_share",
)


class Output(NamedTuple):
    """One headline output of a profile, in the paper's terms, the paper's figure, and where the
    paper's finding holds: below (``"<"``) or at least (``">="``) ``threshold``."""

    name: str
    label: str
    paper: str
    holds_when: str
    threshold: float

    def holds(self, value: float) -> bool:
        """Whether the paper's finding holds at ``value`` of this output."""
        return finding_holds((self.holds_when, self.threshold), value)

    @property
    def finding(self) -> str:
        """The finding's condition, in words."""
        return f"{self.holds_when} {self.threshold:g}"


OUTPUTS = (
    Output(
        "entanglement_share_close",
        "TGI's share of TGI's and BOIDS' entanglements, markers under 6 cm (Fig. 4d)",
        "under 0.13 (TGI / BOIDS under 0.15)",
        "<",
        0.13,
    ),
    Output(
        "entanglement_share_overlap",
        "TGI's share of TGI's and BOIDS' entanglements, bodies overlapping (Fig. 4b)",
        "under 0.13 (TGI / BOIDS under 0.15)",
        "<",
        0.13,
    ),
    Output(
        "autonomy_followers",
        "TGI followers' degree of autonomy (Fig. 3e)",
        "0.50, nearly twice the leader's 0.26 (here: at least 0.45)",
        ">=",
        0.45,
    ),
    Output(
        "stimulated_ratio",
        "TGI followers' stimulated share / individual control's",
        "about 0.5 (here: under 0.6)",
        "<",
        0.6,
    ),
    Output(
        "gathered_share",
        "share of TGI trials gathered in the goal area",
        "1.0 (10 of 10)",
        ">=",
        1.0,
    ),
    Output(
        "closest_close_share",
        "share of a TGI trial the closest pair is under 6 cm (Fig. 4e)",
        "small: mostly above 6 cm (here: under 0.5)",
        "<",
        0.5,
    ),
)


class Design(NamedTuple):
    """A Morris design: the parameters, their ranges, the points and how each is run."""

    names: list[str]  # InsectModel fields
    bounds: list[list[float]]  # [low, high] of each
    trajectories: int
    seed: int  # of the design (SALib's sampler and the analysis' bootstrap)
    seeds: list[int]  # trial seeds, the same for every profile
    arena: str
    duration: float  # s per trial at most
    simulator: str = ""  # provenance.trial_code_digest() of the code its samples were run on

    @property
    def problem(self) -> dict[str, Any]:
        """SALib's problem."""
        return {"num_vars": len(self.names), "names": self.names, "bounds": self.bounds}

    def points(self) -> np.ndarray:
        """(trajectories * (d + 1), d) the profiles, trajectory by trajectory."""
        return morris_sample.sample(
            self.problem, N=self.trajectories, num_levels=LEVELS, seed=self.seed
        )

    def trials(self, points: np.ndarray) -> dict[Trial, list[tuple[int, str, int]]]:
        """Each trial to run and the (point, algorithm, seed) it stands for (a point met twice
        is one trial: a trial is fully determined by what it runs)."""
        out: dict[Trial, list[tuple[int, str, int]]] = {}
        for row, point in enumerate(points):
            overrides = tuple(
                (f"model.{name}", float(v))
                for name, v in zip(self.names, point.tolist(), strict=True)
            )
            for algorithm in ALGORITHMS:
                for seed in self.seeds:
                    trial = Trial(algorithm, seed, self.arena, self.duration, overrides)
                    out.setdefault(trial, []).append((row, algorithm, seed))
        return out


def design_of(
    space: Mapping[str, Dimension],
    names: Sequence[str] | None,
    trajectories: int,
    seeds: int,
    arena: str,
    duration: float,
    seed: int = 1,
) -> Design:
    """The design over the varied dimensions of ``space`` (or the ``names`` of them)."""
    varied = [d for d in space.values() if d.kind != "fixed"]
    if names:
        unknown = sorted(set(names) - {d.name for d in varied})
        if unknown:
            raise ValueError(f"not varied parameters of the model space: {', '.join(unknown)}")
        varied = [d for d in varied if d.name in names]
    if len(varied) < 2 or trajectories < 2 or seeds < 1:
        raise ValueError("a Morris design needs 2 or more parameters, trajectories and a seed")
    return Design(
        [d.name for d in varied],
        [[d.low, d.high] for d in varied],
        trajectories,
        seed,
        list(range(1, seeds + 1)),
        arena,
        duration,
        trial_code_digest(),
    )


def _records(lines: Sequence[str]) -> dict[tuple[int, str, int], dict[str, Any]]:
    """A store's trials by (point, algorithm, seed): a line cut short by a kill is dropped (and
    rerun), a rebase's note is no trial."""
    records = {}
    for line in lines:
        try:
            r = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(r, dict) and "point" in r:
            records[(r["point"], r["algorithm"], r["seed"])] = r["metrics"]
    return records


class SampleStore:
    """The finished trials of one design, one JSON line each after a line naming the design:
    appended and flushed to disk as each finishes, read back to resume."""

    def __init__(self, path: Path, design: Design):
        self.path = path
        self.records: dict[tuple[int, str, int], dict[str, Any]] = {}
        header = {"design": design._asdict()}
        if path.exists() and path.stat().st_size:
            lines = path.read_text().splitlines()
            if json.loads(lines[0]) != json.loads(json.dumps(header)):
                raise ValueError(
                    f"{path} holds the samples of another design (other parameters, ranges, "
                    "seeds or trial code); give another --out, or remove it to start again"
                )
            self.records = _records(lines[1:])
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(header) + "\n")

    def add(self, keys: Iterable[tuple[int, str, int]], metrics: Mapping[str, Any]) -> None:
        """A finished trial's kept metrics, for each (point, algorithm, seed) it stands for."""
        kept = {k: metrics[k] for k in KEPT}
        with self.path.open("a") as f:
            for point, algorithm, seed in keys:
                self.records[(point, algorithm, seed)] = kept
                f.write(
                    json.dumps({"point": point, "algorithm": algorithm, "seed": seed,
                                "metrics": kept}) + "\n"
                )  # fmt: skip
            f.flush()
            os.fsync(f.fileno())


def _normal(metrics: Mapping[str, Any]) -> str:
    """A trial's kept metrics as the store writes them, for an exact comparison."""
    return json.dumps({k: metrics[k] for k in KEPT}, sort_keys=True)


def rebase(path: Path, design: Design, checks: int, jobs: int, scheduler: str | None) -> int:
    """Take the store at ``path``, made by other trial code for ``design``, as this code's if
    ``checks`` of its stored trials (spread over it) give their stored metrics exactly when run
    here: its header then names this code, and a note of the check follows it. How many were
    checked (0: the store is this code's already). ValueError for a store of another design, one
    with fewer stored trials than ``checks``, or a trial that comes out otherwise."""
    lines = path.read_text().splitlines()
    stored_design = json.loads(lines[0])["design"]
    here = json.loads(json.dumps(design._asdict()))
    if stored_design == here:
        return 0
    if {**stored_design, "simulator": here["simulator"]} != here:
        raise ValueError(f"{path} holds the samples of another design; --rebase cannot take it")
    records = _records(lines[1:])
    done = [
        (trial, keys[0])
        for trial, keys in design.trials(design.points()).items()
        if all(k in records for k in keys)
    ]
    if checks < 1 or len(done) < checks:
        raise ValueError(f"--rebase needs 1 to {len(done)} trials to check (the stored ones)")
    chosen = dict(done[k] for k in np.linspace(0, len(done) - 1, checks).round().astype(int))
    for trial, metrics, _ in run_headless(list(chosen), jobs, scheduler):
        if _normal(metrics) != _normal(records[chosen[trial]]):
            point, algorithm, seed = chosen[trial]
            raise ValueError(
                f"{path}: {algorithm} seed {seed} at point {point} comes out otherwise with this "
                "trial code; its samples cannot be taken as this code's"
            )
    note = {"rebased": {"from": stored_design["simulator"], "to": design.simulator,
                        "trials_checked": len(chosen), "commit": commit()}}  # fmt: skip
    kept = [json.dumps({"design": here}), *lines[1:], json.dumps(note)]
    staged = path.with_suffix(".rebased")
    staged.write_text("\n".join(kept) + "\n")
    staged.replace(path)  # at once: a kill leaves the old store or the new one
    return len(chosen)


def run_design(
    design: Design,
    store: SampleStore,
    jobs: int,
    scheduler: str | None,
    budget: int | None = None,
) -> int:
    """Run the design's trials the store lacks (at most ``budget`` of them), storing each as it
    finishes; how many ran."""
    todo = [
        (trial, keys)
        for trial, keys in design.trials(design.points()).items()
        if not all(k in store.records for k in keys)
    ]
    todo = todo[:budget] if budget is not None else todo
    keys_of = dict(todo)
    with tqdm(total=len(todo), desc="profiles' trials", unit="trial") as bar:
        for trial, metrics, _ in run_headless(list(keys_of), jobs, scheduler):
            store.add(keys_of[trial], metrics)
            bar.update()
    return len(todo)


def _mean(values: Sequence[float | None]) -> float:
    known = [v for v in values if v is not None]
    return float(np.mean(known)) if known else math.nan


def _share(a: float, b: float) -> float:
    """a's share of a + b (0.5 when both are 0: no difference)."""
    return a / (a + b) if a + b > 0 else 0.5


def profile_outputs(trials: Mapping[str, Sequence[Mapping[str, Any]]]) -> dict[str, float]:
    """One profile's headline outputs (OUTPUTS) from its trials' kept metrics, by algorithm."""

    def mean(algorithm: str, key: str) -> float:
        return _mean([m[key] for m in trials[algorithm]])

    def tgi_share(key: str) -> float:
        return _share(mean("tgi", key), mean("boids", key))

    tgi_stimulated, individual_stimulated = (
        mean(a, "stimulated_fraction_followers") for a in ("tgi", "individual")
    )
    return {
        "entanglement_share_close": tgi_share("entanglements"),
        "entanglement_share_overlap": tgi_share("entanglements_overlapping"),
        "autonomy_followers": mean("tgi", "autonomy_followers"),
        "stimulated_ratio": tgi_stimulated / individual_stimulated
        if individual_stimulated > 0
        else math.nan,
        "gathered_share": float(
            np.mean([m["time_to_gathered_s"] is not None for m in trials["tgi"]])
        ),
        "closest_close_share": mean("tgi", "closest_pair_close_share"),
    }  # fmt: skip


def _done(design: Design, store: SampleStore, row: int) -> bool:
    return all((row, a, s) in store.records for a in ALGORITHMS for s in design.seeds)


def outputs(
    design: Design, store: SampleStore, under_way: bool = False
) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The points of the complete trajectories (every trial of each of their points stored)
    and each output at them; with ``under_way``, instead the points of the first trajectory
    not complete from its start up to its first point not done (the steps so far)."""
    points = design.points()
    d = len(design.names)

    def rows_of(t: int) -> range:
        return range(t * (d + 1), (t + 1) * (d + 1))

    complete = [
        t for t in range(design.trajectories) if all(_done(design, store, r) for r in rows_of(t))
    ]
    rows = [row for t in complete for row in rows_of(t)]
    if under_way:
        rest = [t for t in range(design.trajectories) if t not in complete]
        rows = []
        for row in rows_of(rest[0]) if rest else ():
            if not _done(design, store, row):
                break
            rows.append(row)
    values = [
        profile_outputs({a: [store.records[(row, a, s)] for s in design.seeds] for a in ALGORITHMS})
        for row in rows
    ]
    return points[rows], {o.name: np.array([v[o.name] for v in values]) for o in OUTPUTS}


def holding(values: Mapping[str, np.ndarray]) -> dict[str, dict[str, float]]:
    """For each output defined at every profile of ``values``: at how many its paper's finding
    holds, of how many, and its lowest, median and highest value."""
    out = {}
    for o in OUTPUTS:
        y = values.get(o.name)
        if y is None or not len(y) or not np.all(np.isfinite(y)):
            continue
        out[o.name] = {
            "holds": float(sum(o.holds(float(v)) for v in y)),
            "profiles": float(len(y)),
            "lowest": float(np.min(y)),
            "median": float(np.median(y)),
            "highest": float(np.max(y)),
        }
    return out


def noise_floor(design: Design, store: SampleStore, rows: Sequence[int]) -> dict[str, float]:
    """For each output, the mu* that the seeds' noise alone would give: each profile's outputs
    on one seed at a time give the variance of its mean over the seeds; an elementary effect is
    the difference of two such means over a jump of 2/3 of the range, and the mean |N(0, sd)| is
    sd sqrt(2 / pi). NaN with one seed or where an output is undefined. A parameter whose mu*
    is near it is not told apart from the seeds' noise."""
    if len(design.seeds) < 2:
        return {o.name: math.nan for o in OUTPUTS}
    per_seed = [
        [
            profile_outputs({a: [store.records[(row, a, s)]] for a in ALGORITHMS})
            for s in design.seeds
        ]
        for row in rows
    ]
    jump = LEVELS / (2 * (LEVELS - 1))  # of the unit range, SALib's
    out = {}
    for o in OUTPUTS:
        y = np.array([[one[o.name] for one in seeds] for seeds in per_seed], dtype=float)
        if not len(y) or not np.all(np.isfinite(y)):
            out[o.name] = math.nan
            continue
        variance_of_mean = float(np.mean(np.var(y, axis=1, ddof=1))) / len(design.seeds)
        out[o.name] = math.sqrt(2 * variance_of_mean) / jump * math.sqrt(2 / math.pi)
    return out


def analyse(
    design: Design, points: np.ndarray, values: Mapping[str, np.ndarray]
) -> dict[str, dict[str, dict[str, float | None]]]:
    """Morris indices of each output: {output: {parameter: {mu_star, mu_star_conf, sigma,
    mu}}}, mu* scaled to the parameter's range as SALib gives it (the output's change over a
    jump of 2/3 of the range)."""
    result: dict[str, dict[str, dict[str, float | None]]] = {}
    for name, y in values.items():
        if not len(y) or not np.all(np.isfinite(y)):
            continue  # an output some profile left undefined cannot be screened
        si = morris_analysis.analyze(
            design.problem, points, y, num_levels=LEVELS, seed=design.seed, print_to_console=False
        )
        one = len(y) <= len(design.names) + 1  # a single trajectory: no spread, no interval
        result[name] = {
            p: {
                "mu_star": float(si["mu_star"][k]),
                "mu_star_conf": None if one else float(si["mu_star_conf"][k]),
                "sigma": None if one else float(si["sigma"][k]),
                "mu": float(si["mu"][k]),
            }
            for k, p in enumerate(design.names)
        }
    return result


def sobol(
    design: Design,
    points: np.ndarray,
    values: Mapping[str, np.ndarray],
    indices: Mapping[str, Mapping[str, Mapping[str, float | None]]],
    top: int,
) -> dict[str, dict[str, Any]]:
    """For each screened output, Sobol indices of its ``top`` parameters of largest mu* on the
    quadratic surrogate fitted to the complete trajectories' profiles (``points``, ``values``),
    with the surrogate's held-out R^2 and RMSE (each trajectory left out in turn)."""
    d = len(design.names)
    groups = np.arange(len(points)) // (d + 1)
    out: dict[str, dict[str, Any]] = {}
    for name, per_parameter in indices.items():
        chosen = sorted(per_parameter, key=lambda p: -(per_parameter[p]["mu_star"] or 0.0))[:top]
        columns = [design.names.index(p) for p in chosen]
        bounds = [design.bounds[j] for j in columns]
        y = values[name]
        try:
            surrogate = fit_surrogate(chosen, bounds, points[:, columns], y, groups)
        except ValueError as exc:  # too few profiles for the surface's terms
            out[name] = {"error": str(exc)}
            continue
        found = sobol_indices(surrogate, points[:, columns], y, seed=design.seed)
        r2 = surrogate.r2_held_out  # NaN for an output no profile changed
        out[name] = {
            "r2_held_out": r2 if math.isfinite(r2) else None,
            "rmse_held_out": surrogate.rmse_held_out,
            "profiles": surrogate.profiles,
            "indices": {p: i._asdict() for p, i in found.items()},
        }
    return out


class Reversal(NamedTuple):
    """One step of a trajectory (one parameter moved, the others held) across which a finding
    starts or stops holding."""

    output: str
    parameter: str
    before: float  # the parameter's value, in its unit
    after: float
    output_before: float
    output_after: float
    holds_after: bool


def reversals(
    design: Design, points: np.ndarray, values: Mapping[str, np.ndarray]
) -> list[Reversal]:
    """Every step of the trajectories ``points`` hold (each from its start, whole or in part)
    across which an output crosses its finding's threshold: which assumption, crossing which
    value, reverses which finding."""
    d = len(design.names)
    out = []
    for output in OUTPUTS:
        y = values.get(output.name)
        if y is None:
            continue
        for k in range(len(points) - 1):
            if (k + 1) % (d + 1) == 0:
                continue  # the next trajectory's start: no step
            moved = np.flatnonzero(points[k + 1] != points[k])
            if len(moved) != 1 or not np.isfinite(y[k : k + 2]).all():
                continue
            if output.holds(float(y[k])) != output.holds(float(y[k + 1])):
                j = int(moved[0])
                out.append(
                    Reversal(
                        output.name,
                        design.names[j],
                        float(points[k, j]),
                        float(points[k + 1, j]),
                        float(y[k]),
                        float(y[k + 1]),
                        output.holds(float(y[k + 1])),
                    )
                )
    return out


def reversal_table(
    found: Sequence[Reversal],
    points: int,
    title: str = "Which assumptions reverse which finding",
    where: str = "the complete trajectories",
) -> list[str]:
    """The page's table of :func:`reversals`, by output and parameter."""
    lines = [
        f"## {title}",
        "",
        f"Each step of {where} ({points} profiles) moves one parameter with the others held; "
        "listed are the steps across which an output crosses the threshold where the paper's "
        "finding holds.",
        "",
    ]
    if not found:
        return [*lines, "No step crossed a threshold.", ""]
    label = {o.name: f"{o.label} {o.finding}" for o in OUTPUTS}
    lines += [
        "| finding | assumption | from | to | output | the finding then |",
        "|---|---|---:|---:|---:|---|",
    ]
    lines += [
        f"| {label[r.output]} | `{r.parameter}` | {r.before:.4g} | {r.after:.4g} | "
        f"{r.output_before:.3g} -> {r.output_after:.3g} | {'holds' if r.holds_after else 'fails'} |"
        for r in sorted(found, key=lambda r: (r.output, r.parameter, r.before))
    ]
    return [*lines, ""]


def _shown(value: float | None, form: str) -> str:
    """A figure, or n/a where one trajectory cannot give it."""
    return "n/a" if value is None else form.format(value)


def markdown(
    design: Design,
    complete: int,
    indices: Mapping[str, Any],
    made_by: str,
    found: Sequence[Reversal] = (),
    under_way: tuple[int, Sequence[Reversal]] = (0, ()),
    sobol_found: Mapping[str, Any] | None = None,
    floor: Mapping[str, float] | None = None,
    spread: Mapping[str, Mapping[str, float]] | None = None,
) -> str:
    """DIR/morris.md: per output, the parameters ranked by mu* and the Sobol indices of the
    first of them (``sobol_found``, :func:`sobol`), beside the seeds' noise floor (``floor``,
    :func:`noise_floor`), after where each finding holds over the screened profiles
    (``spread``, :func:`holding`); then the reversals; then, when a trajectory
    is under way (``under_way``: its profiles done and their reversals), the reversals of its
    steps so far (single elementary effects: no ranking)."""
    lines = [
        "# Which behaviours decide the findings: Morris screening",
        "",
        f"Made by `{made_by}` at {commit()}: {complete} of {design.trajectories} trajectories "
        f"complete over {len(design.names)} model parameters (config/model_space.yaml), "
        f"{len(design.seeds)} seed(s) per algorithm and profile, {design.arena} arena, "
        f"{design.duration:g} s trials. mu*: the mean absolute change of the output over a "
        "jump of two thirds of a parameter's range (95 % bootstrap interval); sigma: how much "
        "that change depends on the other parameters (interactions, non-linearity).",
        "",
    ]
    if spread:
        lines += [
            "## Where the findings hold over the screened profiles",
            "",
            "Each profile of the complete trajectories is a point of the whole model space "
            "(every range at once); a finding that holds in none of them is one no combination "
            "of the screened values reproduces.",
            "",
            "| output | the paper's finding (here) | profiles where it holds | lowest | median "
            "| highest |",
            "|---|---|---:|---:|---:|---:|",
        ]
        lines += [
            f"| {o.label} | {o.finding} | {int(s['holds'])} of {int(s['profiles'])} | "
            f"{s['lowest']:.3g} | {s['median']:.3g} | {s['highest']:.3g} |"
            for o in OUTPUTS
            if (s := spread.get(o.name))
        ]
        lines.append("")
    for output in OUTPUTS:
        ranked = sorted(indices.get(output.name, {}).items(), key=lambda kv: -kv[1]["mu_star"])
        lines += [f"## {output.label}", "", f"The paper: {output.paper}.", ""]
        if not ranked:
            lines += ["Not screened: no complete trajectory, or a profile left it undefined.", ""]
            continue
        lines += ["| parameter | mu* | 95 % | sigma | mu |", "|---|---:|---:|---:|---:|"]
        lines += [
            f"| `{p}` | {s['mu_star']:.3g} | {_shown(s['mu_star_conf'], '+- {:.2g}')} "
            f"| {_shown(s['sigma'], '{:.3g}')} | {s['mu']:.3g} |"
            for p, s in ranked[:10]
        ]
        noise = (floor or {}).get(output.name, math.nan)
        if math.isfinite(noise):
            lines += [
                "",
                f"The seeds' noise alone gives mu* about {noise:.3g} (from each profile's "
                f"{len(design.seeds)} seeds): a parameter near it is not told apart from noise.",
            ]
        lines += ["", f"![{output.name}](morris_{output.name}.png)", ""]
        lines += sobol_table((sobol_found or {}).get(output.name), output.name)
    if complete:
        lines += reversal_table(found, complete * (len(design.names) + 1))
    done, partial = under_way
    if done > 1:
        lines += reversal_table(
            partial,
            done,
            "The trajectory under way: its steps so far",
            "the trajectory under way so far",
        )
    return "\n".join(lines)


def sobol_table(found: Mapping[str, Any] | None, output: str) -> list[str]:
    """The page's Sobol table of one output (nothing before two complete trajectories)."""
    if not found:
        return []
    if "error" in found:
        return [f"No Sobol indices: {found['error']}.", ""]
    r2 = _shown(found["r2_held_out"], "{:.2f}")
    lines = [
        f"Sobol indices of its {len(found['indices'])} largest, on a quadratic surrogate of the "
        f"{found['profiles']} profiles (held out a trajectory at a time: R^2 "
        f"{r2}, RMSE {found['rmse_held_out']:.3g}; the rest of the "
        "variance is the other parameters' and the seeds'), 95 % intervals from refits:",
        "",
        "| parameter | first order | 95 % | total order | 95 % |",
        "|---|---:|---:|---:|---:|",
    ]
    lines += [
        f"| `{p}` | {i['first']:.2f} | {i['first_low']:.2f} to {i['first_high']:.2f} | "
        f"{i['total']:.2f} | {i['total_low']:.2f} to {i['total_high']:.2f} |"
        for p, i in sorted(found["indices"].items(), key=lambda kv: -kv[1]["total"])
    ]
    if found["r2_held_out"] is not None and found["r2_held_out"] <= 0:
        lines += [
            "",
            "The surrogate predicts the trajectories it was not fitted to no better than their "
            "mean: these indices describe its surface, not the simulator, and do not show that "
            "these parameters decide the output.",
        ]
    return [*lines, "", f"![sobol {output}](sobol_{output}.png)", ""]


def figures(indices: Mapping[str, Any], out: Path, floor: Mapping[str, float]) -> None:
    """A mu*-sigma plot per output, the eight largest mu* named, the seeds' noise floor drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {o.name: o.label for o in OUTPUTS}
    for name, per_parameter in indices.items():
        fig, ax = plt.subplots(figsize=(6.5, 5))
        mu_star = np.array([s["mu_star"] for s in per_parameter.values()])
        sigma = np.array([s["sigma"] or 0.0 for s in per_parameter.values()])
        ax.scatter(mu_star, sigma, s=14)
        for k in np.argsort(-mu_star)[:8]:
            ax.annotate(list(per_parameter)[k], (mu_star[k], sigma[k]), fontsize=7)
        if math.isfinite(floor.get(name, math.nan)):
            ax.axvline(floor[name], color="grey", linestyle="--", label="the seeds' noise alone")
            ax.legend(fontsize=7)
        ax.set_xlabel("mu* (mean |elementary effect|)")
        ax.set_ylabel("sigma")
        ax.set_title(labels[name], fontsize=9)
        fig.tight_layout()
        fig.savefig(out / f"morris_{name}.png", dpi=110)
        plt.close(fig)


def sobol_figures(found: Mapping[str, Any], out: Path) -> None:
    """Per output, the first- and total-order indices of its surrogate as bars, with their
    95 % intervals."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {o.name: o.label for o in OUTPUTS}
    for name, one in found.items():
        if "error" in one:
            continue
        names = list(one["indices"])
        at = np.arange(len(names))
        fig, ax = plt.subplots(figsize=(6.5, 3.8))
        for shift, order, colour in ((-0.2, "first", "tab:blue"), (0.2, "total", "tab:orange")):
            i = [one["indices"][p] for p in names]
            value = np.array([x[order] for x in i])
            spread = np.array([[v - x[f"{order}_low"], x[f"{order}_high"] - v]
                               for v, x in zip(value, i, strict=True)]).T  # fmt: skip
            ax.bar(at + shift, value, 0.4, yerr=np.maximum(spread, 0), label=f"{order} order",
                   color=colour, capsize=3)  # fmt: skip
        ax.set_xticks(at, names, rotation=20, ha="right", fontsize=7)
        ax.set_ylabel("Sobol index")
        r2 = _shown(one["r2_held_out"], "{:.2f}")
        ax.set_title(f"{labels[name]} (surrogate's held-out R^2 {r2})", fontsize=9)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"sobol_{name}.png", dpi=110)
        plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    """Run (or resume) the screening, then analyse what is stored."""
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="sensitivity", description=__doc__.split("\n\n")[0])
    ap.add_argument("--trajectories", type=int, required=True)
    ap.add_argument("--seeds", type=int, default=2, help="trial seeds per algorithm and profile")
    ap.add_argument("--parameters", help="only these varied parameters, comma-separated")
    ap.add_argument("--arena", default="paper")
    ap.add_argument("--duration", type=float, default=300.0, help="s per trial at most")
    ap.add_argument("--jobs", type=int, default=2, help="local workers (0: in this process)")
    ap.add_argument("--scheduler", help="tcp://HOST:PORT of a running Dask cluster")
    ap.add_argument("--budget", type=int, help="run at most this many trials now (resumable)")
    ap.add_argument(
        "--rebase",
        type=int,
        metavar="N",
        help="the store was made by other trial code: rerun N of its trials here and take it "
        "as this code's if each gives its stored metrics exactly",
    )
    ap.add_argument(
        "--sobol",
        type=int,
        default=5,
        metavar="K",
        help="Sobol indices of each output's K parameters of largest mu* (0: none)",
    )
    ap.add_argument("--design-seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    default = from_values(InsectModel, ARENA_SIM_DEFAULTS.load())
    try:
        design = design_of(
            load_model_space(default),
            [p.strip() for p in args.parameters.split(",")] if args.parameters else None,
            args.trajectories,
            args.seeds,
            args.arena,
            args.duration,
            args.design_seed,
        )
        out = Path(args.out)
        if args.rebase is not None and (out / SAMPLES).exists():
            checked = rebase(out / SAMPLES, design, args.rebase, args.jobs, args.scheduler)
            print(f"sensitivity: {checked} stored trials rerun, each as stored")
        store = SampleStore(out / SAMPLES, design)
    except ValueError as exc:
        ap.error(str(exc))
    run_design(design, store, args.jobs, args.scheduler, args.budget)
    points, values = outputs(design, store)
    complete = len(points) // (len(design.names) + 1)
    indices = analyse(design, points, values) if complete else {}
    found_sobol = (
        sobol(design, points, values, indices, args.sobol) if complete >= 2 and args.sobol else {}
    )
    found = reversals(design, points, values)
    done = [r for r in range(len(design.points())) if _done(design, store, r)]
    floor = noise_floor(design, store, done)
    floor_kept = {k: v if math.isfinite(v) else None for k, v in floor.items()}
    spread = holding(values)
    partial_points, partial_values = outputs(design, store, under_way=True)
    under_way = (len(partial_points), reversals(design, partial_points, partial_values))
    kept = {"design": design._asdict(), "complete": complete, "indices": indices,
            "reversals": [r._asdict() for r in found],
            "under_way": {"profiles": under_way[0],
                          "reversals": [r._asdict() for r in under_way[1]]},
            "sobol": found_sobol,
            "noise_floor": floor_kept, "holding": spread}  # fmt: skip
    (out / "morris.json").write_text(json.dumps(kept, indent=1) + "\n")
    figures(indices, out, floor)
    sobol_figures(found_sobol, out)
    made_by = " ".join(["sensitivity", *argv])
    page = markdown(
        design, complete, indices, made_by, found, under_way, found_sobol, floor, spread
    )
    (out / "morris.md").write_text(page + "\n")
    print(f"sensitivity: {complete} of {design.trajectories} trajectories complete; {out}")


if __name__ == "__main__":
    main()
