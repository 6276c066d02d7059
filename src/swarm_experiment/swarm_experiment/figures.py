"""The paper's figures with matplotlib (PNG, no display needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from .arrival import ARRIVED_FRACTION
from .metrics import (
    GOAL_DISTANCES,
    Metrics,
    RunData,
    closest_pairs,
    final_goal,
    final_groups,
    measure,
    within_key,
)

ENTANGLEMENT_LINE = 0.06  # m: closer than this, cyborgs entangle (paper, Fig. 4d, 4e)


def paths(
    run: RunData, out: Path, rocks: list | None = None, size: tuple[float, float] | None = None
) -> None:
    """Fig. 3b: leader's path (yellow), followers' (blue), stimulation points (red), final positions
    (black for the leader's group of the sensing graph; other groups in colours, as squares)."""
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_paths(ax, run, rocks, size, stimulation=True)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{run.algorithm}: paths, stimulation points, final positions")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


class PathsSheet:
    """Many trials' paths on one figure, a small panel each (as :func:`paths`, without the
    stimulation points), filled one trial at a time so that no trial's record is kept longer."""

    COLUMNS = 5
    PANEL = 2.6  # in, a panel's side

    def __init__(self, panels: int, title: str):
        rows = max(1, -(-panels // self.COLUMNS))
        columns = min(max(panels, 1), self.COLUMNS)
        self.fig, axes = plt.subplots(
            rows, columns, figsize=(columns * self.PANEL, rows * self.PANEL + 0.5), squeeze=False
        )
        self.axes = list(axes.flat)
        for ax in self.axes:
            ax.set_axis_off()
        self.fig.suptitle(title)

    def draw(
        self,
        panel: int,
        run: RunData,
        caption: str,
        rocks: list | None = None,
        size: tuple[float, float] | None = None,
    ) -> None:
        """Trial ``run`` into panel ``panel`` (0-based, row by row), captioned."""
        ax = self.axes[panel]
        ax.set_axis_on()
        draw_paths(ax, run, rocks, size, stimulation=False)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(caption, fontsize=8)

    def save(self, out: Path) -> None:
        """The sheet as a PNG at ``out``; the figure is closed."""
        self.fig.tight_layout()
        self.fig.savefig(out, dpi=100)
        plt.close(self.fig)


def draw_paths(
    ax: Any,
    run: RunData,
    rocks: list | None,
    size: tuple[float, float] | None,
    stimulation: bool,
) -> None:
    """A run's rocks, goal region, paths, (optionally) stimulation points and final positions
    coloured by group of the sensing graph, onto ``ax``."""
    for rock in rocks or []:
        ax.fill(*np.array(rock).T, color="0.6", zorder=1)
    gx, gy, r = final_goal(run)
    ax.add_patch(plt.Circle((gx, gy), r, color="green", alpha=0.15, zorder=0))
    for x, y in [run.goal[:2], *((c.x, c.y) for c in run.goal_changes)][:-1]:  # earlier goals
        ax.add_patch(plt.Circle((x, y), r, color="green", fill=False, ls="--", zorder=0))
    ids = [int(i) for i in run.ids]
    for col, cid in enumerate(ids):
        leader = cid == run.leader_id
        seen = run.tracked[:, col]
        ax.plot(
            run.x[seen, col],
            run.y[seen, col],
            color="gold" if leader else "tab:blue",
            lw=2.0 if leader else 0.8,
            zorder=3 if leader else 2,
        )
    stim = [(p.time, p.cyborg_id) for p in run.applied if p.cyborg_id in ids] if stimulation else []
    if stim:
        k = np.clip(np.searchsorted(run.times, [t for t, _ in stim]), 0, len(run.times) - 1)
        cols = [ids.index(i) for _, i in stim]
        ax.scatter(
            run.x[k, cols],
            run.y[k, cols],
            s=14,
            facecolors="none",
            edgecolors="red",
            lw=0.6,
            zorder=4,
            label="stimulation",
        )
    # final positions coloured by group of the sensing graph: the leader's black, others apart
    final = final_groups(run)
    leader_group = final[ids.index(run.leader_id)]
    for g in sorted(set(final.tolist())):
        at = final == g
        own = g == leader_group and g >= 0
        ax.scatter(
            run.x[-1, at],
            run.y[-1, at],
            s=12 if own else 18,
            color="black" if own else f"C{(g + 2) % 10}",
            marker="o" if own else "s",
            zorder=5,
            label="final positions, leader's group" if own else f"cut off: group {g}",
        )
    if size:
        ax.set_xlim(0, size[0])
        ax.set_ylim(0, size[1])
    ax.set_aspect("equal")


def autonomy_bars(groups: dict[str, tuple[list[float], list[float]]], out: Path) -> None:
    """Fig. 3e: degree of autonomy of the leader (under conventional control) and of the
    followers, mean and std, per group."""
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(groups), 4))
    labels = list(groups)
    x = np.arange(len(labels))
    for offset, idx, color, name in (
        (-0.2, 0, "gold", "leader (conventional control)"),
        (0.2, 1, "tab:blue", "followers"),
    ):
        means = [np.mean(groups[g][idx]) for g in labels]
        stds = [np.std(groups[g][idx]) for g in labels]
        ax.bar(x + offset, means, 0.38, yerr=stds, color=color, capsize=4, label=name)
    ax.set_xticks(x, labels)
    ax.set_ylim(0, 1)
    ax.set_ylabel("degree of autonomy")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def entanglement_box(counts: dict[str, list[int]], out: Path) -> None:
    """Fig. 4a: entanglements per trial, one box per algorithm."""
    fig, ax = plt.subplots(figsize=(1.8 + 1.4 * len(counts), 4))
    ax.boxplot(list(counts.values()), whis=1.5)
    ax.set_xticks(range(1, len(counts) + 1), list(counts))
    ax.set_ylabel("entanglements per trial")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def save_graph(fig, ax, out: Path, xlabel: str, ylabel: str) -> None:
    """Label a graph of shares (0 to 1), add its legend and write it to ``out``."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def arrival_curve(runs: dict[str, Sequence[Metrics]], out: Path) -> None:
    """The share of the swarm within each of ``GOAL_DISTANCES`` (m) of the goal point at the end
    of the trials, mean and std over ``runs`` (their metrics), one line per algorithm."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, metrics in runs.items():
        shares = np.array([[measure(m, within_key(d)) for d in GOAL_DISTANCES] for m in metrics])
        ax.errorbar(
            GOAL_DISTANCES, shares.mean(axis=0), yerr=shares.std(axis=0), capsize=3, label=name
        )
    ax.axhline(ARRIVED_FRACTION, color="grey", lw=0.8, ls="--")  # the share the goal area needs
    save_graph(
        fig, ax, out, "distance from the goal point (m)", "share of the swarm within it at the end"
    )


def min_distance(run: RunData, out: Path) -> None:
    """Fig. 4d, 4e: the smallest pair distance over time, red where one of that pair was
    stimulated."""
    series, pair = closest_pairs(run)
    t = run.times - run.times[0]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, series, color="0.3", lw=0.8)
    stim = np.zeros(len(t), dtype=bool)
    for p in run.applied:
        stim |= (
            (run.times >= p.time)
            & (run.times <= p.time + p.duration)
            & np.any(pair == p.cyborg_id, axis=1)
        )
    ax.scatter(t[stim], series[stim], s=6, color="red", label="one of the pair stimulated")
    ax.axhline(ENTANGLEMENT_LINE, color="red", ls="--", lw=0.8, label="6 cm")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("min pair distance (m)")
    ax.set_title(f"{run.algorithm}: minimum distance among all pairs")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def position_error(run: RunData, out: Path) -> None:
    """The onboard localisers' position error over the run: mean and 95th percentile over the
    cyborgs whose estimate is tracked, and the share tracked."""
    est = run.estimates
    if est is None:
        raise ValueError("a run with mocap sensing has no onboard estimates to draw")
    err = np.where(est.tracked, est.error, np.nan)
    seen = est.tracked.any(axis=1)
    t = est.times - est.times[0]
    mean = np.full(len(t), np.nan)
    p95 = np.full(len(t), np.nan)
    mean[seen] = np.nanmean(err[seen], axis=1)
    p95[seen] = np.nanpercentile(err[seen], 95, axis=1)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, mean, color="0.2", lw=0.8, label="mean")
    ax.plot(t, p95, color="tab:orange", lw=0.8, label="95th percentile")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("position error (m)")
    share = ax.twinx()
    share.plot(t, est.tracked.mean(axis=1), color="tab:blue", lw=0.6, alpha=0.6)
    share.set_ylim(0, 1.05)
    share.set_ylabel("share tracked", color="tab:blue")
    ax.set_title(f"{run.algorithm}, onboard sensing: the localisers' error while tracked")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def sweep(
    name: str, values: Sequence[Any], by_value: dict, measures: tuple[str, ...], out: Path
) -> None:
    """Each measure's mean (with its standard deviation) against the swept parameter's values,
    one line per algorithm."""
    fig, axes = plt.subplots(1, len(measures), figsize=(4 * len(measures), 3.5))
    x = np.arange(len(values))
    for ax, key in zip(np.atleast_1d(axes), measures, strict=True):
        for algorithm in next(iter(by_value.values())):
            mean = [by_value[str(v)][algorithm]["mean"][key] for v in values]
            std = [by_value[str(v)][algorithm]["std"][key] for v in values]
            mean = [np.nan if m is None else m for m in mean]  # not measured at that value
            std = [np.nan if s is None else s for s in std]
            ax.errorbar(x, mean, yerr=std, marker="o", capsize=3, label=algorithm)
        ax.set_xticks(x, [str(v) for v in values])
        ax.set_xlabel(name)
        ax.set_title(key)
    np.atleast_1d(axes)[0].legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def calibration(rows: list[dict], target: float, tolerance: float, out: Path) -> None:
    """The calibration search: the leader's autonomy (mean, sd) against v_threshold,
    one line per theta_threshold, with the target band; hollow markers where the leader reached
    the goal in fewer than 90 % of the trials."""
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.axhspan(target - tolerance, target + tolerance, color="green", alpha=0.15, label="paper")
    for theta in sorted({r["theta"] for r in rows}):
        line = sorted((r for r in rows if r["theta"] == theta), key=lambda r: r["v"])
        v = [r["v"] for r in line]
        bar = ax.errorbar(
            v, [r["mean"] for r in line], yerr=[r["sd"] for r in line], capsize=3, marker=""
        )
        for r in line:
            full = r["leader_reached_fraction"] >= 0.9
            ax.plot(
                r["v"],
                r["mean"],
                "o",
                color=bar[0].get_color(),
                markerfacecolor=bar[0].get_color() if full else "none",
            )
        bar.set_label(f"theta_threshold {theta:g} rad")
    save_graph(fig, ax, out, "v_threshold (m/s)", "leader's degree of autonomy, whole trial")
