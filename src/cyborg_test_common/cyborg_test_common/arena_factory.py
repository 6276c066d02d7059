"""Engines for tests, built from the shipped config so tests pin the documented model."""

from __future__ import annotations

from functools import lru_cache

import yaml

from arena_sim.arena import Arena
from arena_sim.engine import ArenaEngine
from arena_sim.mocap import MocapParams
from arena_sim.model import InsectModel
from cyborg_common.parameter import from_values

from . import ROOT

CONFIG = ROOT / "config"


@lru_cache
def params() -> dict:
    return yaml.safe_load((CONFIG / "arena_sim.yaml").read_text())["arena_sim"]["ros__parameters"]


def model(**changes) -> InsectModel:
    return from_values(
        InsectModel, {f"model.{k}": v for k, v in {**params()["model"], **changes}.items()}
    )


@lru_cache
def arena(name: str = "paper", scale: float = 1.0) -> Arena:
    a = Arena.load(CONFIG / "arenas" / f"{name}.yaml")
    return a if scale == 1.0 else a.scaled(scale)


def engine(
    n: int = 20,
    seed: int = 1,
    name: str = "paper",
    scale: float = 1.0,
    mocap: MocapParams | None = None,
    **model_changes,
) -> ArenaEngine:
    return ArenaEngine(
        arena(name, scale), model(**model_changes), n, seed, dt=params()["physics_dt"], mocap=mocap
    )
