"""launch/: the launch files are what swarm_experiment.launch_files writes from graph.py, and
name every node of the graphs with its package, executable, parameter files and remaps."""

from __future__ import annotations

import yaml

from cyborg_test_common.graph_harness import ROOT
from swarm_experiment.graph import RECORDER, SimExperiment, real_graph, sim_graph, sim_swarm
from swarm_experiment.launch_files import LAUNCH_FILES, SIM_SHARED, launch_files


def test_the_committed_launch_files_are_what_the_graph_description_writes():
    written = launch_files()
    assert sorted(written) == sorted(LAUNCH_FILES)
    for name, text in written.items():
        committed = (ROOT / "launch" / name).read_text()
        assert committed == text, f"launch/{name} is stale: python -m swarm_experiment.launch_files"


def nodes_of(name: str) -> list[dict]:
    return [
        e["node"]
        for e in yaml.safe_load((ROOT / "launch" / name).read_text())["launch"]
        if "node" in e
    ]


def test_each_graph_node_has_its_launch_entry():
    config = ROOT / "config"
    graphs = {
        "sim.launch.yaml": sim_graph(SimExperiment(), ROOT / "out" / "bag", 1, 2),
        "real.launch.yaml": real_graph(
            "tgi", ROOT / "out" / "bag", config / "mocap_vrpn.yaml", config / "radio_serial.yaml"
        ),
    }
    shared = yaml.safe_load((ROOT / "launch" / SIM_SHARED).read_text())["/**"]["ros__parameters"]
    assert shared == sim_swarm(SimExperiment())  # the swarm and its arena frame, once
    for name, graph in graphs.items():
        common = shared if name == "sim.launch.yaml" else {}
        entries = nodes_of(name)
        assert [(e["pkg"], e["exec"], e["name"]) for e in entries] == [
            (n.package, n.executable, n.name) for n in graph
        ], name
        for entry, spec in zip(entries, graph, strict=True):
            files = [p["from"] for p in entry.get("param", []) if "from" in p]
            assert len(files) == len(spec.params_files) + bool(common)
            assert not common or files[0].endswith(f"/launch/{SIM_SHARED}")
            assert [(r["from"], r["to"]) for r in entry.get("remap", [])] == list(spec.remaps)
            # its own values and the shared ones: every parameter the graph gives it, once
            own = {p["name"]: p["value"] for p in entry.get("param", []) if "name" in p}
            assert not set(own) & set(common), (name, spec.name)
            given = {k: v for k, v in spec.parameters.items() if k not in own}
            # each node but the recorder (which reads none of them) is given them alike: the
            # shared file gives no node a value the graph does not
            assert given == ({} if spec.name == RECORDER else common), (name, spec.name)
