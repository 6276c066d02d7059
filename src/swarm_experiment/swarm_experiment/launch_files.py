"""Launch files for a lab machine with ROS 2 Jazzy installed, written from the one graph
description (:mod:`swarm_experiment.graph`), never by hand.

    python -m swarm_experiment.launch_files [--out launch]

- ``launch/sim.launch.yaml``: the simulated paper experiment (``sim_graph`` of the default
  experiment), its bag in ``$(var out)/bag``;
- ``launch/real.launch.yaml``: the graph against the lab (``real_graph``), with the arguments
  ``mocap_params``, ``radio_params``, ``algorithm`` and ``out``.

The simulated graph's swarm size and arena frame, which every node reads, are written once, in a
shared ``/**:`` parameter file beside its launch file (``launch/sim.shared.yaml``), which every
node of the file reads first.

``ros2 launch swarm_experiment real.launch.yaml mocap_params:=...`` composes the graph with a
mocap driver, foxglove_bridge or ``ros2 bag`` in a lab's own launch files. What the launchers add
is not in them: ``real_run``'s pre-flight (mocap_check, the radio first), the restart of a node
that exits, the run's custom data in the bag, and the report (``scripts/report.sh`` reports any
bag). ``src/swarm_experiment/test/test_launch_files.py`` checks that the committed files are what
this writes, so a
node added to graph.py without its launch entry fails the suite. ``launch`` is not on PyPI:
these files are not launched on machines without a Jazzy install.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import yaml

from cyborg_common.config import config_dir

from .graph import (
    ARENA_DEFAULTS,
    PLANNERS,
    NodeSpec,
    SimExperiment,
    real_graph,
    sim_graph,
    sim_swarm,
)

__all__ = ["LAUNCH_FILES", "SIM_SHARED", "launch_files", "main", "shared_values"]

SHARE_CONFIG = "$(find-pkg-share cyborg_common)/config"
SHARE_LAUNCH = "$(find-pkg-share swarm_experiment)/launch"
SIM_SHARED = "sim.shared.yaml"  # the simulated graph's shared parameters
LAUNCH_FILES = ("sim.launch.yaml", SIM_SHARED, "real.launch.yaml")
OUT = Path("/launch-out")  # a placeholder for $(var out), replaced in the text
HEADER = "# Written by `python -m swarm_experiment.launch_files` from graph.py: do not edit.\n"


def shared_values(nodes: list[NodeSpec], values: dict[str, Any]) -> dict[str, Any]:
    """Those of ``values`` that each of ``nodes`` given one of them is given alike: what a shared
    ``/**:`` file may hold for them all (ValueError if a node is given another value)."""
    for spec in nodes:
        for k, v in spec.parameters.items():
            if k in values and v != values[k]:
                raise ValueError(f"{spec.name} is given {k}={v!r}, not the shared {values[k]!r}")
    return values


def _launch(
    nodes: list[NodeSpec],
    args: dict[str, str],
    subst: Callable[[str], str],
    shared: tuple[str, dict[str, Any]] | None = None,
) -> dict:
    """A launch description (launch_yaml's layout) of ``nodes`` with launch arguments ``args``
    (name: default); ``subst`` turns the graph's concrete values into substitutions. With a
    ``shared`` parameter file (its path and values), those values are left to it."""

    def value(v: Any) -> Any:
        return (
            subst(v) if isinstance(v, str) else [value(x) for x in v] if isinstance(v, list) else v
        )

    path, common = shared if shared else ("", {})
    entries: list[dict[str, Any]] = [{"arg": {"name": k, "default": d}} for k, d in args.items()]
    for spec in nodes:
        arguments = list(spec.arguments)
        if "--custom-data" in arguments:  # the launcher's record of the run: not in a launch file
            arguments = arguments[: arguments.index("--custom-data")]
        entry: dict[str, Any] = {"pkg": spec.package, "exec": spec.executable, "name": spec.name}
        if arguments:
            entry["args"] = " ".join(value(a) for a in arguments)
        params = [{"from": path}] if shared else []
        params += [{"from": value(str(f))} for f in spec.params_files]
        params += [
            {"name": k, "value": value(v)} for k, v in spec.parameters.items() if k not in common
        ]
        if params:
            entry["param"] = params
        if spec.remaps:
            entry["remap"] = [{"from": a, "to": b} for a, b in spec.remaps]
        entries.append({"node": entry})
    return {"launch": entries}


def _shared_file(values: dict[str, Any]) -> dict:
    """A shared ``/**:`` parameter file of ``values``."""
    return {"/**": {"ros__parameters": values}}


def launch_files() -> dict[str, str]:
    """Each launch file's name and text."""
    # config/ as installed, and where its files lead (a symlink install links each one)
    configs = {str(config_dir().resolve()), str((config_dir() / "swarm.yaml").resolve().parent)}

    def paths(text: str) -> str:
        for config in configs:
            text = text.replace(config, SHARE_CONFIG)
        return text.replace(str(OUT), "$(var out)")

    world = ARENA_DEFAULTS.load()  # the simulated base station's ports, as configured
    ports = (world["base_station.port"], world["base_station.driver_port"])
    sim = sim_graph(SimExperiment(), OUT / "bag", *ports)
    # the swarm and its arena frame, which every node of the simulated graph reads
    swarm = shared_values(sim, sim_swarm(SimExperiment()))
    mocap, radio = (
        (config_dir() / "mocap_vrpn.yaml").resolve(),
        (config_dir() / "radio_serial.yaml").resolve(),
    )
    real = [
        replace(spec, parameters={**spec.parameters, "algorithm": "$(var algorithm)"})
        if spec.name == PLANNERS
        else spec
        for spec in real_graph("tgi", OUT / "bag", mocap, radio)
    ]
    real_paths = {str(mocap): "$(var mocap_params)", str(radio): "$(var radio_params)"}

    def real_subst(text: str) -> str:
        return paths(real_paths.get(text, text))

    described = {
        "sim.launch.yaml": _launch(
            sim, {"out": "sim_run"}, paths, (f"{SHARE_LAUNCH}/{SIM_SHARED}", swarm)
        ),
        SIM_SHARED: _shared_file(swarm),
        "real.launch.yaml": _launch(
            real,
            {
                "mocap_params": f"{SHARE_CONFIG}/mocap_vrpn.yaml",
                "radio_params": f"{SHARE_CONFIG}/radio_serial.yaml",
                "algorithm": "tgi",
                "out": "real_run",
            },
            real_subst,
        ),
    }
    return {
        name: HEADER + yaml.safe_dump(text, sort_keys=False, width=100)
        for name, text in described.items()
    }


def main(argv: list[str] | None = None) -> None:
    """Write the launch files."""
    ap = argparse.ArgumentParser(prog="launch_files", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("launch"))
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name, text in launch_files().items():
        (args.out / name).write_text(text)
        print(f"launch_files: {args.out / name}")


if __name__ == "__main__":
    main()
