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
from cyborg_common.sensing import ImuSample, UwbRound
from cyborg_common.swarm import SwarmDefinition

from .arena import Arena, load_arena
from .base_station import BaseStation, BaseStationParams, Command, StopCommand
from .engine import ArenaEngine, StepResult
from .mocap import MocapParams, parse_scripted
from .model import InsectModel
from .sensors import ImuParams, OnboardSensors, UwbParams

__all__ = ["DEFAULTS", "World", "WorldStep", "apply_commands", "build_world", "step_world"]

DEFAULTS = Defaults("arena_sim.yaml", "arena_sim")


@dataclass
class World:
    """What arena_sim simulates: the field, the insects, the base station and, when enabled, the
    backpacks' onboard sensors."""

    arena: Arena
    engine: ArenaEngine
    station: BaseStation
    sensors: OnboardSensors | None = None


@dataclass(frozen=True)
class WorldStep:
    """What one step of the world produced: the engine's events and mocap, and the onboard
    sensors' samples (none when they are off)."""

    result: StepResult
    imu: list[ImuSample]
    ranges: list[UwbRound]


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
    sensors = None
    if values["sensors.enabled"]:
        # a generator of their own (the third child of the seed): sensing never changes the run
        rng = np.random.default_rng(np.random.SeedSequence(values["seed"]).spawn(3)[2])
        sensors = OnboardSensors(
            swarm.size,
            from_values(ImuParams, values),
            from_values(UwbParams, values),
            np.array(swarm.anchors).reshape(-1, 2),
            arena,
            rng,
        )
    return World(arena, engine, station, sensors)


def step_world(world: World, commands: Iterable[Command]) -> WorldStep:
    """One step: the base station's commands reach the backpacks, the engine steps, the sensors
    sample the new state."""
    engine = world.engine
    apply_commands(engine, commands)
    t0, yaw0 = engine.t, engine.heading.copy()
    result = engine.step()
    if world.sensors is None:
        return WorldStep(result, [], [])
    speed = np.hypot(engine.velocity[:, 0], engine.velocity[:, 1])
    imu, ranges = world.sensors.sample(t0, engine.t, yaw0, engine.heading, engine.pos, speed)
    return WorldStep(result, imu, ranges)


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
