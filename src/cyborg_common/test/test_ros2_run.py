"""scripts/ros2_run.sh resolves PKG EXE through the ament index like `ros2 run` does."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from cyborg_test_common.graph_harness import ROS2_RUN


def make_prefix(root: Path, pkg: str, exe: str, body: str) -> Path:
    (root / "share/ament_index/resource_index/packages").mkdir(parents=True)
    (root / "share/ament_index/resource_index/packages" / pkg).touch()
    (root / "lib" / pkg).mkdir(parents=True)
    script = root / "lib" / pkg / exe
    script.write_text(f"#!/usr/bin/env bash\n{body}\n")
    script.chmod(0o755)
    return root


def run(args: list[str], prefix: Path | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "CYBORG_NO_ROS2CLI": "1"}
    if prefix is not None:
        env["AMENT_PREFIX_PATH"] = f"{prefix}:{env.get('AMENT_PREFIX_PATH', '')}"
    return subprocess.run(
        ["bash", str(ROS2_RUN), *args], env=env, capture_output=True, text=True, timeout=60
    )


def test_resolves_executable_and_passes_arguments_verbatim(tmp_path):
    prefix = make_prefix(tmp_path / "p", "fakepkg", "show", 'printf "<%s>" "$@"')
    r = run(
        [
            "fakepkg",
            "show",
            "--ros-args",
            "-p",
            "rate:=2.5",
            "-p",
            "name:=a b",
            "--params-file",
            "x.yaml",
        ],
        prefix,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout == "<--ros-args><-p><rate:=2.5><-p><name:=a b><--params-file><x.yaml>"


def test_exit_code_of_the_executable_is_kept(tmp_path):
    prefix = make_prefix(tmp_path / "p", "fakepkg", "fail", "exit 7")
    assert run(["fakepkg", "fail"], prefix).returncode == 7


def test_unknown_executable_names_the_ones_there(tmp_path):
    prefix = make_prefix(tmp_path / "p", "fakepkg", "show", "true")
    r = run(["fakepkg", "nope"], prefix)
    assert r.returncode == 1
    assert "no 'nope'" in r.stderr and "show" in r.stderr


def test_unknown_package_is_a_clear_error():
    r = run(["no_such_pkg", "x"])
    assert r.returncode == 1 and "Package 'no_such_pkg' not found" in r.stderr


def test_usage_error():
    assert run(["only_pkg"]).returncode == 2


def test_installed_executable_of_the_workspace_runs():
    r = run(["cyborg_common", "topic_check", "--help"])
    assert r.returncode == 0, r.stderr
    assert "usage: topic_check" in r.stdout
