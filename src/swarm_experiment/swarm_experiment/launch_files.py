"""Launch files for a lab machine with ROS 2 Jazzy installed, written from the one graph
description (:mod:`swarm_experiment.graph`), never by hand.

    python -m swarm_experiment.launch_files [--out launch]

- ``launch/sim.launch.yaml``: the simulated paper experiment (``sim_graph`` of the default
  experiment), its bag in ``$(var out)/bag``;
- ``launch/real.launch.yaml``: the graph against the lab (``real_graph``), with the arguments
  ``mocap_params``, ``radio_params``, ``algorithm`` and ``out``.

``ros2 launch swarm_experiment real.launch.yaml mocap_params:=...`` composes the graph with a
mocap driver, foxglove_bridge or ``ros2 bag`` in a lab's own launch files. What the launchers add
is not in them: ``real_run``'s pre-flight (mocap_check, the radio first), the restart of a node
that exits, the run's custom data in the bag, and the report (``scripts/report.sh`` reports any
bag). ``tests/swarm_experiment/test_launch_files.py`` checks that the committed files are what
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

from .graph import ARENA_DEFAULTS, PLANNERS, NodeSpec, SimExperiment, real_graph, sim_graph

__all__ = ["LAUNCH_FILES", "launch_files", "main"]

SHARE_CONFIG = "$(find-pkg-share cyborg_common)/config"
OUT = Path("/launch-out")  # a placeholder for $(var out), replaced in the text
HEADER = "# Written by `python -m swarm_experiment.launch_files` from graph.py: do not edit.\n"


def _launch(nodes: list[NodeSpec], args: dict[str, str], subst: Callable[[str], str]) -> dict:
    """A launch description (launch_yaml's layout) of ``nodes`` with launch arguments ``args``
    (name: default); ``subst`` turns the graph's concrete values into substitutions."""

    def value(v: Any) -> Any:
        return (
            subst(v) if isinstance(v, str) else [value(x) for x in v] if isinstance(v, list) else v
        )

    entries: list[dict[str, Any]] = [{"arg": {"name": k, "default": d}} for k, d in args.items()]
    for spec in nodes:
        arguments = list(spec.arguments)
        if "--custom-data" in arguments:  # the launcher's record of the run: not in a launch file
            arguments = arguments[: arguments.index("--custom-data")]
        entry: dict[str, Any] = {"pkg": spec.package, "exec": spec.executable, "name": spec.name}
        if arguments:
            entry["args"] = " ".join(value(a) for a in arguments)
        params = [{"from": value(str(f))} for f in spec.params_files]
        params += [{"name": k, "value": value(v)} for k, v in spec.parameters.items()]
        if params:
            entry["param"] = params
        if spec.remaps:
            entry["remap"] = [{"from": a, "to": b} for a, b in spec.remaps]
        entries.append({"node": entry})
    return {"launch": entries}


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
        "sim.launch.yaml": _launch(sim, {"out": "sim_run"}, paths),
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


LAUNCH_FILES = ("sim.launch.yaml", "real.launch.yaml")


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
