"""scripts/setup.sh rebuilds when what the build produces changes, and only then: its stamp of
the inputs, computed by its own inputs_hash on a small tree."""

from __future__ import annotations

import subprocess
from pathlib import Path

from cyborg_test_common.graph_harness import ROOT

SETUP = ROOT / "scripts" / "setup.sh"


def inputs_hash(root: Path) -> str:
    """setup.sh's inputs_hash of the tree at ``root`` (the function cut from the script)."""
    text = SETUP.read_text()
    function = text[text.index("inputs_hash() {") :]
    function = function[: function.index("\n}\n") + 3]
    script = f"ROOT={root}\nROS_SYSTEM=/nonexistent\n{function}inputs_hash\n"
    return subprocess.run(["bash", "-c", script], capture_output=True, text=True, check=True).stdout


def test_editing_config_rebuilds_nothing_but_new_files_and_sources_do(tmp_path):
    for name, text in (("requirements/python.txt", "numpy\n"), ("src/pkg/a.py", "x = 1\n")):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    (tmp_path / "config").mkdir()
    swarm = tmp_path / "config" / "swarm.yaml"
    swarm.write_text("size: 20\n")
    first = inputs_hash(tmp_path)
    assert len(first.strip()) == 64
    swarm.write_text("size: 12\n")  # a lab's edit: read at run time
    assert inputs_hash(tmp_path) == first
    (tmp_path / "config" / "lab.yaml").write_text("{}\n")  # a new file is linked by a build
    added = inputs_hash(tmp_path)
    assert added != first
    (tmp_path / "src" / "pkg" / "a.py").write_text("x = 2\n")
    assert inputs_hash(tmp_path) != added
