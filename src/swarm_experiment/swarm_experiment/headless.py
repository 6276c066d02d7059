"""The graph's cores in one process: the headless transport of the same graph.

:class:`HeadlessGraph` takes the node list of :func:`swarm_experiment.graph.sim_graph`, builds
each node's core from the values that node would run with (:meth:`NodeSpec.values`), with the
builders the nodes themselves call, and steps them on simulated time in the order the nodes'
callbacks run:

1. arena_sim, each physics step: the base station's commands reach the insects, the engine
   steps, its mocap frames go to the bridge (as the MocapFrame messages of the simulated graph),
   telemetry goes back to the radio;
2. the control chain, as the nodes run it, event by event: the bridge publishes a state on each
   complete frame (or at ``publish_rate`` without ``publish_on_frame``), the leader and the
   followers plan on it as it arrives (at most at their ``control_rate``), the tracker decides
   as each plan arrives, and the radio driver sends what one round decided in one frame, through
   the same wire protocol to the same base station; its tick keeps the link (acks, heartbeat,
   watchdogs) at ``tick_rate``.

A step's frames all reach the bridge at the step's time, so the planners take at most one of the
states published on them: the first stamped with that time, when a round is due then (the states
before it are stamped no newer than one they were offered already, the ones after it with the
same time). The bridge takes the frames up to that one and the rest each as one block
(:meth:`SwarmEstimator.add_block`: the same rule as frame by frame), and only the
state the planners take is a full snapshot with velocities; of the others the recorder keeps
what it keeps of every state (stamp, positions, tracked).

With onboard sensing (an onboard_localiser in the list) the world's IMU samples and ranging
rounds go to the localiser as they fall, and the control chain runs on the localiser's state at
its ``publish_rate`` instead of the bridge's, which is still recorded (the ground truth of the
metrics), as the nodes' remaps wire it.

What it drops is only the transport between them: no DDS delay or loss, and the radio frames go
through memory (:class:`LoopbackLink`) instead of UDP. Topics are recorded as the bag would
hold them: /swarm/state, /radio/applied (what the driver sent), /arena/events.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from arena_sim.base_station import BaseStation, Command
from arena_sim.engine import StepResult
from arena_sim.mocap import MocapFrame
from arena_sim.world import WorldStep, build_world, step_world
from backpack_radio.driver import driver_from_values
from cyborg_common.arena_frame import arena_frame_from_values
from cyborg_common.contract import Role
from cyborg_common.mocap_frame import PoseBlock
from cyborg_common.plan_round import PlanRound
from cyborg_common.pulse import Pulse
from cyborg_common.stamps import wire_time
from cyborg_common.swarm import swarm_from_values
from cyborg_common.swarm_state import SwarmArrays
from mocap_bridge.estimator import FrameStates, estimator_from_values
from onboard_localiser.localiser import localiser_from_values
from stim_tracker.tracker import plan_inputs, tracker_from_values
from tgi_planner.conventional import GoalPlanners
from tgi_planner.factory import (
    PlanningRound,
    build_leader,
    hears_leader,
    hosted_followers,
)
from tgi_planner.plan import round_of
from tgi_planner.tgi import LeaderAnnouncement

from .arrival import arrived
from .graph import (
    ARENA_SIM,
    BRIDGE,
    LEADER,
    LOCALISER,
    PLANNERS,
    RADIO,
    TRACKER,
    NodeSpec,
    goal_of,
)
from .metrics import Estimates, RunData
from .records import AppliedPulse, OnboardEstimate, RecordedEvent

__all__ = ["HeadlessGraph", "LoopbackLink", "Timer"]

EPS = 1e-9  # s: timers due "at" a step's time fire on it despite float rounding


class LoopbackLink:
    """The radio driver's transport, connected in memory to a base station instead of by UDP."""

    def __init__(self, station: BaseStation):
        self.station = station
        self.now = 0.0  # s, set by the loop before the driver runs
        self._inbox = bytearray()
        self._commands: list[Command] = []
        self.peer_known = False  # the station sends telemetry once it has heard the driver

    def open(self) -> None:
        """Nothing to open: the station is always there."""

    def close(self) -> None:
        """Nothing to close."""

    def write(self, data: bytes) -> None:
        """A frame to the station: its commands wait for the arena, its acks for the driver."""
        commands, replies = self.station.receive(data, self.now)
        self._commands += commands
        self._inbox += b"".join(replies)
        self.peer_known = True

    def read(self) -> bytes:
        """What the station sent since the last call."""
        data = bytes(self._inbox)
        self._inbox.clear()
        return data

    def take_commands(self) -> list[Command]:
        """The commands the station received, for the arena to apply (its poll)."""
        commands, self._commands = self._commands, []
        return commands

    def send_telemetry(self, now: float) -> None:
        """The station's telemetry due at ``now``, once it knows where the driver is."""
        if self.peer_known:
            self._inbox += b"".join(self.station.telemetry(now))


@dataclass
class Timer:
    """A node timer on simulated time: due at 0, period, 2 period, ..."""

    period: float  # s
    next_due: float = 0.0

    def due(self, now: float) -> bool:
        """Whether it fires at ``now`` (and, if so, schedule the next)."""
        if now + EPS < self.next_due:
            return False
        self.next_due += self.period
        return True


def states_of(s: SwarmArrays) -> FrameStates:
    """One published state, in the columns the recorder keeps."""
    return FrameStates(
        np.array([s.stamp]),
        s.x[None].copy(),
        s.y[None].copy(),
        s.tracked[None].copy(),
        np.ones(1, bool),
        s.heading[None].copy(),
    )


@dataclass
class Recording:
    """What a recorder would keep of a headless run. /swarm/state in blocks of states."""

    states: list[FrameStates] = field(default_factory=list)
    count: int = 0  # states recorded
    applied: list[AppliedPulse] = field(default_factory=list)
    events: list[RecordedEvent] = field(default_factory=list)
    pulses: list[tuple[float, Pulse]] = field(default_factory=list)  # the tracker's /swarm/stimulus
    estimates: list[OnboardEstimate] = field(default_factory=list)  # onboard/state

    def add(self, states: FrameStates) -> None:
        """The states published, of those after each frame of a block (seen_any: there is one)."""
        if not states.seen_any.all():
            states = FrameStates(*(column[states.seen_any] for column in states))
        if len(states.stamp):
            self.states.append(states)
            self.count += len(states.stamp)

    def column(self, name: str, n: int) -> np.ndarray:
        """One column of every state recorded, one row per state ((0, n) before one)."""
        if not self.states:
            return np.zeros((0,) if name == "stamp" else (0, n))
        return np.concatenate([getattr(s, name) for s in self.states])


class HeadlessGraph:
    """The cores of ``nodes`` (a :func:`~swarm_experiment.graph.sim_graph` list), wired in
    memory."""

    def __init__(self, nodes: Sequence[NodeSpec], algorithm: str, seed: int):
        spec = {n.name: n for n in nodes}
        self.algorithm, self.seed = algorithm, seed
        sim = spec[ARENA_SIM].values()
        self.swarm = swarm_from_values(sim)
        self.leader_mask = np.array([self.swarm.role(i) is Role.LEADER for i in self.swarm.ids])
        self.world = world = build_world(sim, self.swarm)
        self.arena, self.engine = world.arena, world.engine
        self.link = LoopbackLink(world.station)

        bridge = spec[BRIDGE].values()
        self.estimator = estimator_from_values(bridge, self.swarm, arena_frame_from_values(bridge))
        self.publish_on_frame = bridge["publish_on_frame"]
        self.state_timer = Timer(1.0 / bridge["publish_rate"])
        # onboard sensing: the localisers' state drives the control chain, the bridge's is recorded
        self.localiser = None
        if LOCALISER in spec:
            localiser_values = spec[LOCALISER].values()
            self.localiser = localiser_from_values(localiser_values, self.swarm)
            self.onboard_timer = Timer(1.0 / localiser_values["publish_rate"])

        leader_values = spec[LEADER].values()
        follower_values = spec[PLANNERS].values()
        self.leader_round = PlanningRound(
            GoalPlanners([build_leader(self.swarm.leader_id, leader_values)]),
            1.0 / leader_values["control_rate"],
        )
        # gather: the followers hear the leader's plans, a round late as over DDS (the leader's
        # plan on a state comes after the followers have planned on it)
        self.announcement = (
            LeaderAnnouncement(self.swarm.leader_id) if hears_leader(follower_values) else None
        )
        self.follower_round = PlanningRound(
            hosted_followers(follower_values, self.swarm, self.announcement),
            1.0 / follower_values["control_rate"],
        )
        self.goal = goal_of(spec[LEADER])

        tracker_values = spec[TRACKER].values()
        self.tracker = tracker_from_values(tracker_values, list(self.swarm.ids))

        radio_values = spec[RADIO].values()
        self.driver = driver_from_values(radio_values, list(self.swarm.ids), self.link)
        self.radio_timer = Timer(1.0 / radio_values["tick_rate"])

        self.state: SwarmArrays | None = None  # the newest /swarm/state
        self.state_received = -np.inf  # s, when the tracker got it
        self.record = Recording()

    # --- one physics step and what follows from it --------------------------------------------

    def step(self) -> StepResult:
        """arena_sim's step, then what the nodes do with it, in their order."""
        engine = self.engine
        step = step_world(self.world, self.link.take_commands())
        result = step.result
        t = engine.t
        self.link.now = t
        self.link.send_telemetry(t)
        self.record.events += [RecordedEvent(e.time, int(e.kind), e.ids) for e in result.events]
        if result.mocap:
            self._bridge(self.deliver_frames(result.mocap), t)
        if not self.publish_on_frame and self.state_timer.due(t):
            self._publish_state(t)
        if self.localiser is not None:
            self._localise(step, t)
        if self.radio_timer.due(t):
            self.driver.tick(t)
            self._record_applied(t)
        return result

    def _bridge(self, block: PoseBlock, t: float) -> None:
        """The bridge takes a step's frames, all received at the step's time ``t`` (s), and
        publishes a state on each (with ``publish_on_frame``); the control chain takes the first
        stamped ``t`` when a planning round is due then (see the module's docstring)."""
        now = wire_time(t)  # the bridge's clock: /clock, in whole nanoseconds
        if not self.publish_on_frame:
            self.estimator.add_block(block, now)
            return
        start = 0
        if self.localiser is None and (self.leader_round.due(now) or self.follower_round.due(now)):
            while start < len(block) and self.estimator.newest_receive != now:
                self._take(block.part(start, start + 1), now)
                start += 1
            if self.estimator.newest_receive == now:
                self._control(self.deliver_state(self.estimator.snapshot(now)), t)
        if start < len(block):
            self._take(block.part(start), now)

    def _take(self, block: PoseBlock, now: float) -> None:
        """The bridge takes frames received at bridge time ``now``; their states are recorded."""
        _, states = self.estimator.add_block(block, now, now=now)
        assert states is not None  # asked for with now
        self.record.add(self.deliver_states(states))

    def _publish_state(self, t: float) -> None:
        """The bridge publishes a state at its rate; the planners plan on it as it arrives, the
        tracker decides as each plan arrives, and the radio sends what that round decided in one
        frame."""
        if not self.estimator.seen_any:
            return
        state = self.deliver_state(self.estimator.snapshot(wire_time(t)))
        self.record.add(self.deliver_states(states_of(state)))
        if self.localiser is None:
            self._control(state, t)

    def _localise(self, step: WorldStep, t: float) -> None:
        """The onboard localiser takes the step's IMU samples and ranging rounds, as its
        subscriptions do, and publishes its state at its rate: the control chain runs on it."""
        loc, ids = self.localiser, np.arange(self.swarm.size)
        assert loc is not None  # localising: onboard sensing is on
        for sample in step.imu:
            loc.add_speeds(ids, sample.speed, np.full(len(ids), sample.speed_variance))
            for i in ids:
                loc.add_imu(int(i), sample.reading(int(i)))
        for ranges in step.ranges:
            loc.add_ranges(ranges)
        if self.onboard_timer.due(t):
            state = self.deliver_state(loc.state(wire_time(t)))
            error = np.hypot(state.x - self.engine.pos[:, 0], state.y - self.engine.pos[:, 1])
            self.record.estimates.append(OnboardEstimate(t, error, state.tracked.copy()))
            self._control(state, t)

    def _control(self, state: SwarmArrays, t: float) -> None:
        """The planners plan on a published state as it arrives, the tracker decides each
        planner's round as it arrives, and the radio sends each round's pulses in one frame."""
        self.state = state
        self.state_received = t
        heard: list[PlanRound] = []
        for planning in (self.leader_round, self.follower_round):
            plans = planning.plan(self.state)
            if not plans:
                continue
            sent = self.deliver_round(round_of(plans, state.stamp, state.frame_id))
            heard.append(sent)
            pulses, _ = self.tracker.decide_round(
                plan_inputs(sent, t), self.state, self.state_received, t
            )
            if pulses:
                self.record.pulses += [(t, pulse) for pulse in pulses]
                for pulse in self.deliver_pulses(pulses, state):
                    self.driver.submit(pulse, t)
                self.driver.send_pending(t)
                self._record_applied(t)
        if self.announcement is not None:  # the followers hear the round after they planned
            for heard_round in heard:
                self.announcement.hear_round(heard_round)

    def _record_applied(self, t: float) -> None:
        """What /radio/applied carries: the pulses the base station acknowledged, at the time the
        driver read the ack."""
        self.record.applied += [
            AppliedPulse(
                t,
                s.pulse.cyborg_id,
                s.pulse.duration,
                int(s.pulse.kind),
                float(np.float32(s.admitted.amplitude)),  # as the message's float32 holds it
            )
            for s in self.driver.take_applied()
        ]
        self.driver.take_refused()  # /radio/refused: no metric reads it, so no record keeps it

    # --- the hops between nodes: in memory here; a subclass may put each through its message ---

    def deliver_frames(self, frames: list[MocapFrame]) -> PoseBlock:
        """A step's mocap frames as the bridge receives them: their visible bodies, stamped in
        whole nanoseconds as a message carries the stamp."""
        return PoseBlock(
            np.array([wire_time(f.stamp) for f in frames]),
            self.swarm.bodies,
            np.stack([f.position for f in frames]),
            np.stack([f.orientation for f in frames]),
            np.stack([f.visible for f in frames]),
        )

    def deliver_state(self, state: SwarmArrays) -> SwarmArrays:
        """A published swarm state as the planners and the tracker receive it."""
        return state

    def deliver_states(self, states: FrameStates) -> FrameStates:
        """Published swarm states as the recorder receives them (the columns it keeps)."""
        return states

    def deliver_round(self, plans: PlanRound) -> PlanRound:
        """A planner's round as the tracker and the followers receive it."""
        return plans

    def deliver_pulses(self, pulses: list[Pulse], state: SwarmArrays) -> list[Pulse]:
        """A tracker's round of pulses, decided on ``state``, as the radio receives it."""
        return pulses

    # --- a trial ------------------------------------------------------------------------------

    def arrived(self) -> bool:
        """The monitor's stop rule, on the newest recorded /swarm/state (the positions the
        metrics read, so a trial it ends has arrived by them too)."""
        if not self.record.states:
            return False
        newest = self.record.states[-1]
        return arrived(newest.x[-1], newest.y[-1], self.goal, self.leader_mask)

    def run(self, duration: float, stop_when_arrived: bool = True) -> RunData:
        """Step until ``duration`` s of simulated time or, if asked, until the swarm has arrived
        (looked at on each recorded state)."""
        recorded = 0
        while self.engine.t < duration - EPS:
            self.step()
            if stop_when_arrived and self.record.count > recorded:
                recorded = self.record.count
                if self.arrived():
                    break
        return self.run_data()

    def run_data(self) -> RunData:
        """The recording so far, as the metrics take it."""
        r, n = self.record, self.swarm.size
        return RunData(
            self.algorithm,
            self.seed,
            np.array(list(self.swarm.ids)),
            self.swarm.leader_id,
            r.column("stamp", n),
            r.column("x", n),
            r.column("y", n),
            r.column("tracked", n).astype(bool),
            self.goal,
            list(r.applied),
            list(r.events),
            Estimates.of(r.estimates),
            heading=r.column("heading", n),
        )
