"""The defaults in ``config/`` (ROS 2 parameter-file layout), read without rclpy.

Nodes declare parameters from these (cyborg_common.ros.node_parameters); batch runs and tests read
them directly, so both use the same values.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NamedTuple

import yaml

from .cli import EXIT_USAGE, ErrorKinds

__all__ = [
    "CONFIG_ERRORS",
    "LEADER_DEFAULTS",
    "ConfigError",
    "Defaults",
    "config_dir",
    "load_defaults",
    "params_file_values",
]


class ConfigError(ValueError):
    """A configuration file is missing or unreadable, or a value in it is invalid."""


CONFIG_ERRORS: ErrorKinds = ((ConfigError, EXIT_USAGE),)
"""What a configuration error means to a shell (:mod:`cyborg_common.cli`)."""


RCL_TRUE = ("Y", "y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON")
RCL_FALSE = ("N", "n", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF")


class _RclLoader(yaml.SafeLoader):
    """YAML as rcl's parameter-file parser reads it: its plain (unquoted) booleans include y and
    n, which PyYAML reads as strings (so ``up: y`` is true for a node: write ``up: "y"``)."""


_RclLoader.add_implicit_resolver(
    "tag:yaml.org,2002:bool",
    re.compile("^(?:" + "|".join(RCL_TRUE + RCL_FALSE) + ")$"),
    list("yYnN"),
)


def _rcl_bool(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> bool:
    return loader.construct_scalar(node) in RCL_TRUE


_RclLoader.add_constructor("tag:yaml.org,2002:bool", _rcl_bool)


def config_dir() -> Path:
    """The directory holding the default YAML files: ``CYBORG_CONFIG_DIR`` if set, else the
    installed share/cyborg_common/config, else the source tree's config/.
    """
    env = os.environ.get("CYBORG_CONFIG_DIR")
    if env:
        return Path(env)
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        return Path(get_package_share_directory("cyborg_common")) / "config"
    except (ImportError, PackageNotFoundError, LookupError):
        return Path(__file__).resolve().parents[3] / "config"


def _flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def load_defaults(file_name: str, section: str) -> dict[str, Any]:
    """Flat ``{name: value}`` of ``/**`` and ``section`` in a parameter file of ``config/``
    (section wins).
    """
    return params_file_values(config_dir() / file_name, section)


def params_file_values(
    path: str | Path, node: str, wildcard: bool = True, named: bool = True
) -> dict[str, Any]:
    """Flat ``{name: value}`` that rcl's ``--params-file`` gives the node named ``node``: the
    sections ``/**`` (unless not ``wildcard``), ``node`` and ``/node`` (unless not ``named``),
    later ones winning.
    """
    path = Path(path)
    try:
        doc = yaml.load(path.read_text(), Loader=_RclLoader) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read parameters from {path}: {exc}") from exc
    if not isinstance(doc, Mapping):
        raise ConfigError(f"{path} is not a ROS 2 parameter file (no node sections)")
    values: dict[str, Any] = {}
    for key in ("/**",) * wildcard + (node, f"/{node}") * named:
        block = doc.get(key) or {}
        values.update(
            _flatten(block.get("ros__parameters") or {}) if isinstance(block, Mapping) else {}
        )
    return values


class Defaults(NamedTuple):
    """Where a node's defaults live in ``config/``: the file and the node's section."""

    file: str
    section: str

    def load(self) -> dict[str, Any]:
        """The flat default values (see :func:`load_defaults`)."""
        return load_defaults(self.file, self.section)


LEADER_DEFAULTS = Defaults("tgi_planner.yaml", "leader_planner")
"""The leader planner's section of config/: its goal region, which the live view draws too."""
