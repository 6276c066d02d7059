"""The simulated world from arena_sim's parameter values: arena, engine (with its mocap
emulation) and base station, built one way for the node and for the headless batch.

:func:`apply_commands` is what the world does with the base station's commands at the start of
each step, in both.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from cyborg_common.config import Defaults
from cyborg_common.parameter import from_values
from cyborg_common.swarm import SwarmDefinition

from .arena import Arena, load_arena
from .base_station import BaseStation, BaseStationParams, Command, StopCommand
from .engine import ArenaEngine
from .mocap import MocapParams, parse_scripted
from .model import InsectModel

__all__ = ["DEFAULTS", "World", "apply_commands", "build_world"]

DEFAULTS = Defaults("arena_sim.yaml", "arena_sim")


@dataclass
class World:
    """What arena_sim simulates: the field, the insects and the base station."""

    arena: Arena
    engine: ArenaEngine
    station: BaseStation


def build_world(values: Mapping[str, Any], swarm: SwarmDefinition) -> World:
    """The world the parameter values describe; ValueError names a bad value."""
    model = from_values(InsectModel, values)
    arena = load_arena(values["arena"])
    mocap = from_values(
        MocapParams,
        values,
        scripted=tuple(parse_scripted(values["mocap.scripted_occlusions"], swarm.bodies)),
    )
    engine = ArenaEngine(
        arena,
        model,
        swarm.size,
        values["seed"],
        dt=values["physics_dt"],
        mocap=mocap,
        leader_id=swarm.leader_id,
    )
    station = BaseStation(swarm.size, from_values(BaseStationParams, values))
    return World(arena, engine, station)


def apply_commands(engine: ArenaEngine, commands: Iterable[Command]) -> None:
    """The base station's commands reach the backpacks: pulses start, stop-alls cut pending ones."""
    for command in commands:
        if isinstance(command, StopCommand):
            engine.stop_all(
                None if command.backpack_ids is None else np.array(command.backpack_ids, int)
            )
        else:
            engine.apply_stimulus(
                command.backpack_id,
                int(command.channel),
                command.amplitude_mv / 1000,
                command.duration_ms / 1000,
                command.frequency_hz,
            )
