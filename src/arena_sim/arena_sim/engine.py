"""The headless arena engine: insects, terrain and contacts, stepped at a fixed ``dt`` (no rclpy).

The node wraps it; batch runs and tests drive it directly. One step:

1. stimuli whose latency has passed take effect: each pulse adds to the insect's habituation;
   with probability p_i * responsiveness it responds (turn left/right, or run forward after a
   cercal pulse), unless overturned or entangled; a response may free a wedged insect;
2. free insects switch between walking and resting bouts (longer rests near walls and rocks:
   thigmotaxis, corner settling);
3. each insect's speed and turn rate: correlated random turning, wall and rock following on
   antenna contact, turning away from neighbours ahead (weak while responding), sand and
   hill effects (uphill slows, a side slope makes it drift downhill);
4. pymunk moves the capsule bodies with those velocities and resolves contacts;
5. hazards on the new state: entanglement of insects in contact (high when one of them is
   responding to a stimulus, low when both move freely), wedging against rocks, overturns on
   steep slopes or in collisions while responding, recovery (fast with a neighbour near,
   slow alone), reaching the goal; each change is an :class:`Event`.

Everything random comes from one seeded generator (mocap noise from another, spawned from the
same seed, so mocap settings never change the insects' trajectories): same seed, same inputs,
same run. Nothing here knows which algorithm sends the stimuli.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch as batch
from scipy.spatial import cKDTree

from backpack_radio.protocol import Channel  # the backpack's stimulation channels
from cyborg_common.contract import MAX_AMPLITUDE_V, ArenaEventKind, Condition
from cyborg_common.swarm_state import SwarmArrays

from .arena import Arena
from .mocap import MocapEmulator, MocapFrame, MocapParams
from .model import Individuals, InsectModel

INSECT, OBSTACLE = 1, 2  # pymunk collision types


# Plain ints for the hot paths (an IntEnum attribute lookup costs about a microsecond).
WALK, REST, RESPOND, ENTANGLED, WEDGED, OVERTURNED = (int(m) for m in Condition)


@dataclass(frozen=True)
class Event:
    """Something that happened to insects at a time and place (an /arena/events message)."""

    kind: ArenaEventKind
    time: float  # s
    ids: tuple[int, ...]
    position: tuple[float, float]


@dataclass(frozen=True)
class StepResult:
    """What one step produced: its events and the mocap frames that fell in it."""

    events: list[Event]
    mocap: list[MocapFrame]


def wrap(a: np.ndarray | float) -> np.ndarray | float:
    """Angles (rad) wrapped into [-pi, pi)."""
    return np.mod(np.asarray(a) + math.pi, 2 * math.pi) - math.pi


class ArenaEngine:
    """The insects, the terrain and their contacts, stepped at a fixed ``dt`` (s)."""

    def __init__(
        self,
        arena: Arena,
        model: InsectModel,
        n: int,
        seed: int,
        dt: float = 0.02,
        mocap: MocapParams | None = None,
        leader_id: int = 0,
    ):
        if n < 1 or dt <= 0:
            raise ValueError("the engine needs n >= 1 insects and dt > 0")
        self.arena, self.model, self.n, self.dt = arena, model, n, dt
        self.leader_id = leader_id
        seeds = np.random.SeedSequence(seed).spawn(2)
        self.rng = np.random.default_rng(seeds[0])
        self.mocap = (
            None if mocap is None else MocapEmulator(n, mocap, np.random.default_rng(seeds[1]))
        )
        self.t = 0.0
        m = model
        self.ind = Individuals.draw(m, n, self.rng)
        self.pos = arena.start_positions(n, self.rng, spacing=m.body_length_max + 0.01)
        self.heading = self.rng.uniform(-math.pi, math.pi, n)
        self.mode = np.where(self.rng.random(n) < 0.5, WALK, REST).astype(np.int8)
        self.noise = np.zeros(n)  # OU turning state, rad/s
        self.velocity = np.zeros((n, 2))  # m/s, measured from the motion
        self.habituation = np.zeros(n)  # recent pulses, decaying with habituation_tau
        self.resp_until = np.full(n, -math.inf)  # s
        self.resp_turn = np.zeros(n)  # rad/s, signed (left positive)
        self.resp_speed = np.zeros(n)  # m/s
        self.pending_time = np.full(n, math.inf)  # s, when the pending pulse takes effect
        self.pending_channel = np.zeros(n, dtype=np.int8)
        self.pending_amplitude = np.zeros(n)  # V
        self.entangled_until = np.full(n, -math.inf)
        self.partner = np.full(n, -1)
        self.disentangled_at = np.full(n, -math.inf)  # s, when its last entanglement ended
        self.reached_goal = np.zeros(n, dtype=bool)
        self.pulses = np.zeros(n, dtype=int)
        self._build_space()

    # --- geometry -------------------------------------------------------------------------------

    def _build_space(self) -> None:
        a, m = self.arena, self.model
        self.space = pymunk.Space()
        self.space.collision_slop = (
            0.001  # m of tolerated overlap (pymunk's default 0.1 assumes pixels)
        )
        static = self.space.static_body
        w, h, k = (
            a.width,
            a.height,
            0.5,
        )  # walls: thick boxes just outside the field, nothing tunnels through
        walls = [
            pymunk.Poly(static, box)
            for box in (
                [(-k, -k), (w + k, -k), (w + k, 0), (-k, 0)],
                [(-k, h), (w + k, h), (w + k, h + k), (-k, h + k)],
                [(-k, 0), (0, 0), (0, h), (-k, h)],
                [(w, 0), (w + k, 0), (w + k, h), (w, h)],
            )
        ]
        rocks = [pymunk.Poly(static, rock) for rock in a.rocks]
        for shape in walls + rocks:
            shape.collision_type = OBSTACLE
            shape.friction = 0.0
        self.space.add(*walls, *rocks)
        self.bodies: list[pymunk.Body] = []
        self._index: dict[pymunk.Shape, int] = {}
        radius = m.body_width / 2
        for i in range(self.n):
            half = max(self.ind.length[i] / 2 - radius, 0.001)
            body = pymunk.Body(1.0, pymunk.moment_for_segment(1.0, (-half, 0), (half, 0), radius))
            body.position = tuple(self.pos[i])
            body.angle = float(self.heading[i])
            shape = pymunk.Segment(body, (-half, 0), (half, 0), radius)
            shape.collision_type = INSECT
            shape.friction = 0.0
            self.space.add(body, shape)
            self.bodies.append(body)
            self._index[shape] = i
        # pymunk's batch API moves every body's state in one call; records come in its native
        # body order (the static body among them), fixed once the bodies are added.
        ids = batch.Buffer()
        batch.get_space_bodies(self.space, batch.BodyFields.BODY_ID, ids)
        by_id = {b.id: i for i, b in enumerate(self.bodies)}
        rows = np.array(
            [by_id.get(int(k), -1) for k in np.frombuffer(ids.int_buf(), dtype=np.intp)]
        )
        self._rows = np.flatnonzero(rows >= 0)  # records that are insects ...
        self._order = rows[self._rows]  # ... and which insect each is
        self._records = len(rows)
        self._read_fields = batch.BodyFields.ANGLE | batch.BodyFields.POSITION
        self._write_fields = batch.BodyFields.VELOCITY | batch.BodyFields.ANGULAR_VELOCITY
        self._read_buffer = batch.Buffer()
        self._write = np.zeros((self._records, 3))
        self._write_buffer = batch.Buffer()
        self._write_buffer.set_float_buf(self._write)
        self._contacts: set[tuple[int, int]] = set()
        self.space.on_collision(INSECT, INSECT, pre_solve=self._insect_contact)

    def _insect_contact(self, arbiter: pymunk.Arbiter, _space, _data) -> None:
        i, j = sorted(self._index[s] for s in arbiter.shapes)
        self._contacts.add((i, j))
        if self.partner[i] == j:
            arbiter.process_collision = False  # entangled: one is on top of the other

    # --- inputs ---------------------------------------------------------------------------------

    def apply_stimulus(
        self, cyborg_id: int, channel: int, amplitude: float, duration: float, frequency: float
    ) -> bool:
        """A pulse train arrives at a backpack now; returns False for one the backpack ignores."""
        if not (0 <= cyborg_id < self.n) or channel not in (0, 1, 2):
            return False
        if not all(math.isfinite(v) and v > 0 for v in (amplitude, duration, frequency)):
            return False
        amplitude = min(amplitude, self.model.max_amplitude)  # the backpack's own clamp
        self.pulses[cyborg_id] += 1
        self.habituation[cyborg_id] += 1.0
        self.pending_time[cyborg_id] = self.t + self.ind.latency[cyborg_id]
        self.pending_channel[cyborg_id] = channel
        self.pending_amplitude[cyborg_id] = amplitude
        return True

    def stop_all(self, ids: np.ndarray | None = None) -> None:
        """Cut pulses that have not taken effect yet; responses already under way run on."""
        if ids is None:
            self.pending_time[:] = math.inf
        else:
            self.pending_time[ids] = math.inf

    def place(self, i: int, x: float, y: float, heading: float, mode: int = WALK) -> None:
        """Put insect ``i`` somewhere (test set-ups and scripted scenarios)."""
        self.pos[i] = (x, y)
        self.heading[i] = heading
        self.mode[i] = int(mode)
        self.bodies[i].position = (x, y)
        self.bodies[i].angle = heading
        self.bodies[i].velocity = (0.0, 0.0)
        self.space.reindex_shapes_for_body(self.bodies[i])

    # --- state ----------------------------------------------------------------------------------

    @property
    def responsiveness(self) -> np.ndarray:
        """0..1: habituation lowers it toward the floor, rest restores it."""
        m = self.model
        return m.habituation_floor + (1 - m.habituation_floor) / (
            1 + self.habituation / m.habituation_half
        )

    def truth(self) -> SwarmArrays:
        """The true swarm state now (what /arena/truth publishes)."""
        s = SwarmArrays.empty(self.n, stamp=self.t)
        s.role[self.leader_id] = 0
        s.tracked[:] = True
        s.last_valid_pose_time[:] = self.t
        s.x[:], s.y[:] = self.pos[:, 0], self.pos[:, 1]
        s.heading[:] = wrap(self.heading)
        s.vx[:], s.vy[:] = self.velocity[:, 0], self.velocity[:, 1]
        s.speed[:] = np.hypot(s.vx, s.vy)
        s.moving_direction[:] = np.where(s.speed > 1e-4, np.arctan2(s.vy, s.vx), s.heading)
        return s

    # --- the step -------------------------------------------------------------------------------

    def step(self) -> StepResult:
        """Advance the world by ``dt``: stimuli, behaviour, motion, contacts, hazards, mocap."""
        m, dt = self.model, self.dt
        events: list[Event] = []
        t0, pos0, yaw0 = self.t, self.pos.copy(), self.heading.copy()
        height, self._slope = self.arena.terrain(self.pos)
        self._take_effect(events)
        self._bouts()
        speed, omega, drift = self._motion()
        self._contacts.clear()
        velocity = (
            speed[:, None] * np.column_stack((np.cos(self.heading), np.sin(self.heading))) + drift
        )
        # a body touching a wall or rock slides along it: its velocity into the obstacle is removed
        touching = self.arena.obstacle_distance(self.pos) < m.body_width / 2 + 0.005
        if touching.any():
            normal = self.arena.obstacle_normal(self.pos[touching])
            into = np.minimum(np.sum(velocity[touching] * normal, axis=1), 0.0)
            velocity[touching] -= into[:, None] * normal
        o, r = self._order, self._rows
        self._write[r, :2] = velocity[o]
        self._write[r, 2] = omega[o]
        batch.set_space_bodies(self.space, self._write_fields, self._write_buffer)
        self.space.step(dt)
        self.t += dt
        self._read_buffer.clear()
        batch.get_space_bodies(self.space, self._read_fields, self._read_buffer)
        state = np.frombuffer(self._read_buffer.float_buf(), dtype=np.float64).reshape(
            self._records, 3
        )[r]
        self.heading[o] = state[:, 0]
        self.pos[o] = state[:, 1:3]
        self.velocity = (self.pos - pos0) / dt
        self._hazards(events)
        self.habituation *= math.exp(-dt / m.habituation_tau)
        frames: list[MocapFrame] = []
        if self.mocap is not None:
            flipped = self.mode == OVERTURNED
            # the marker rides 2 cm above the ground (height at the step's start: 1.5 mm away)
            frames = self.mocap.frames(
                t0, self.t, pos0, self.pos, yaw0, self.heading, height + 0.02, flipped
            )
        return StepResult(events, frames)

    def _take_effect(self, events: list[Event]) -> None:
        m, rng = self.model, self.rng
        due = np.flatnonzero(self.pending_time <= self.t)
        if len(due) == 0:
            return
        self.pending_time[due] = math.inf
        for i in due:
            amplitude, channel = self.pending_amplitude[i], Channel(self.pending_channel[i])
            if self.mode[i] in (OVERTURNED, ENTANGLED) or amplitude < m.min_response_voltage:
                continue
            if rng.random() >= self.ind.response_probability[i] * self.responsiveness[i]:
                continue
            if self.mode[i] == WEDGED:
                if rng.random() >= m.wedge_free_probability:
                    continue
                events.append(self._event(ArenaEventKind.FREED, [i]))
            extra = amplitude - 1.0
            r = self.responsiveness[i]
            if channel == Channel.CERCI:
                speed = self.ind.accel_speed[i] * (0.8 + 0.2 * amplitude / MAX_AMPLITUDE_V)
                self.resp_turn[i] = 0.0
                self.resp_speed[i] = speed
                self.resp_until[i] = self.t + self.ind.accel_distance[i] * (0.6 + 0.4 * r) / speed
            else:
                angle = (
                    self.ind.turn_angle[i]
                    * max(0.2, 1 + m.turn_angle_per_volt * extra)
                    * (0.5 + 0.5 * r)
                )
                angle *= rng.uniform(0.85, 1.15)
                rate = self.ind.turn_rate[i]
                self.resp_turn[i] = rate if channel == Channel.LEFT_ANTENNA else -rate
                self.resp_speed[i] = (
                    0.5 * self.ind.walk_speed[i] * (1 + m.run_speed_per_volt * extra)
                )
                self.resp_until[i] = self.t + angle / rate
            self.mode[i] = RESPOND

    def _bouts(self) -> None:
        m, dt, rng = self.model, self.dt, self.rng
        ended = (self.mode == RESPOND) & (self.resp_until <= self.t)
        self.mode[ended] = WALK
        sheltered = self.arena.obstacle_distance(self.pos) < m.shelter_range
        factor = np.where(sheltered, m.shelter_rest_factor, 1.0)
        u = rng.random(self.n)
        to_rest = (self.mode == WALK) & (u < dt * factor / m.walk_bout_mean)
        to_walk = (self.mode == REST) & (u < dt / (m.rest_bout_mean * factor))
        self.mode[to_rest] = REST
        self.mode[to_walk] = WALK

    def _motion(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m, dt, rng = self.model, self.dt, self.rng
        ground_speed, ground_turn = self.arena.ground_scales(self.pos)
        # correlated random turning (Ornstein-Uhlenbeck)
        self.noise += -self.noise * dt / m.turn_tau + m.turn_noise * math.sqrt(
            2 * dt / m.turn_tau
        ) * rng.normal(size=self.n)
        direction = np.column_stack((np.cos(self.heading), np.sin(self.heading)))
        omega = self.noise * ground_turn
        # antennae: follow a wall or rock felt ahead, along its surface
        head = self.pos + direction * (self.ind.length / 2 + m.antenna_reach)[:, None]
        felt = self.arena.obstacle_distance(head) < 0.005
        if felt.any():
            normal = self.arena.obstacle_normal(head[felt])
            tangent = np.column_stack((-normal[:, 1], normal[:, 0]))
            flip = np.sum(tangent * direction[felt], axis=1) < 0
            tangent[flip] *= -1
            target = np.arctan2(
                tangent[:, 1] + 0.3 * normal[:, 1], tangent[:, 0] + 0.3 * normal[:, 0]
            )
            omega[felt] = m.wall_follow_gain * wrap(target - self.heading[felt])
        # neighbours ahead: turn away, slow down
        slow = np.ones(self.n)
        pairs = cKDTree(self.pos).query_pairs(m.avoid_range, output_type="ndarray")
        if len(pairs):
            avoid = np.zeros(self.n)
            for a, b in ((pairs[:, 0], pairs[:, 1]), (pairs[:, 1], pairs[:, 0])):
                d = self.pos[b] - self.pos[a]
                dist = np.hypot(d[:, 0], d[:, 1])
                bearing = wrap(np.arctan2(d[:, 1], d[:, 0]) - self.heading[a])
                ahead = np.abs(bearing) < m.avoid_cone
                push = np.where(ahead, -np.sign(bearing) * (1 - dist / m.avoid_range), 0.0)
                np.add.at(avoid, a, push)
                np.minimum.at(slow, a[ahead], m.avoid_slowdown)
            responding = self.mode == RESPOND
            omega += m.avoid_gain * avoid * np.where(responding, m.response_avoidance, 1.0)
            slow = np.where(responding, 1.0, slow)
        omega = np.clip(omega, -m.max_turn_rate, m.max_turn_rate)
        # hills: uphill slows, a side slope drifts the insect downhill
        slope = self._slope
        uphill = np.sum(slope * direction, axis=1)
        terrain = np.clip(1 - m.uphill_slowdown * np.maximum(uphill, 0.0), 0.1, 1.0)
        speed = self.ind.walk_speed * ground_speed * terrain * slow
        drift = -m.slope_drift * slope
        mode = self.mode
        responding = mode == RESPOND
        speed = np.where(responding, self.resp_speed * ground_speed * terrain, speed)
        omega = np.where(responding, self.resp_turn + 0.2 * omega, omega)
        entangled = mode == ENTANGLED
        speed = np.where(entangled, speed * m.entangled_speed_factor, speed)
        still = (mode == REST) | (mode == WEDGED) | (mode == OVERTURNED)
        speed[still] = 0.0
        omega[still] = 0.0
        drift[(mode == WEDGED) | (mode == REST)] = 0.0
        # an entangled climber moves on top of its partner
        climbing = np.flatnonzero(entangled & (self.partner >= 0))
        if len(climbing):
            to_partner = self.pos[self.partner[climbing]] - self.pos[climbing]
            drift[climbing] += 0.5 * to_partner
        return speed, omega, drift

    def _hazards(self, events: list[Event]) -> None:
        m, dt, rng = self.model, self.dt, self.rng
        responding = self.mode == RESPOND
        # entanglements end
        for i in np.flatnonzero((self.mode == ENTANGLED) & (self.entangled_until <= self.t)):
            if self.mode[i] != ENTANGLED:
                continue  # ended with its partner just before
            pair = [i, int(self.partner[i])]
            events.append(self._event(ArenaEventKind.ENTANGLEMENT_END, pair))
            for k in pair:
                self.mode[k], self.partner[k], self.disentangled_at[k] = WALK, -1, self.t
        # entanglements start: insects in contact, one driven into the other
        for i, j in sorted(self._contacts):
            if self.mode[i] in (ENTANGLED, OVERTURNED) or self.mode[j] in (ENTANGLED, OVERTURNED):
                continue
            if (
                self.t - max(self.disentangled_at[i], self.disentangled_at[j])
                < m.entangle_refractory
            ):
                continue  # just separated: climbing off, not on
            rate = sum(
                m.entangle_rate_stimulated
                if responding[k]
                else (m.entangle_rate_free if self.mode[k] == WALK else 0.0)
                for k in (i, j)
            )
            if rng.random() < 1 - math.exp(-rate * dt):
                until = self.t + m.entangle_duration_median * math.exp(
                    rng.normal(0, m.entangle_duration_sigma)
                )
                for k, other in ((i, j), (j, i)):
                    self.mode[k], self.entangled_until[k], self.partner[k] = ENTANGLED, until, other
                events.append(self._event(ArenaEventKind.ENTANGLEMENT_START, [i, j]))
            elif responding[i] or responding[j]:
                for k in (i, j):
                    if self.mode[k] != OVERTURNED and rng.random() < m.collision_overturn_rate * dt:
                        self._overturn(k, events)
        # wedging: a moving insect in contact with a rock (body or head) can catch on its edge
        head = (
            self.pos
            + np.column_stack((np.cos(self.heading), np.sin(self.heading)))
            * (self.ind.length / 2)[:, None]
        )
        touching = (
            np.minimum(
                self.arena.rock_distance(self.pos) - m.body_width / 2,
                self.arena.rock_distance(head),
            )
            < m.contact_margin + 0.005
        )
        caught = (
            touching & ((self.mode == WALK) | responding) & (rng.random(self.n) < m.wedge_rate * dt)
        )
        for i in np.flatnonzero(caught):
            self.mode[i] = WEDGED
            events.append(self._event(ArenaEventKind.WEDGED, [int(i)]))
        freed = (self.mode == WEDGED) & (rng.random(self.n) < m.wedge_self_free_rate * dt)
        for i in np.flatnonzero(freed):
            self.mode[i] = WALK
            events.append(self._event(ArenaEventKind.FREED, [i]))
        # overturns on steep slopes
        steep = np.hypot(self._slope[:, 0], self._slope[:, 1]) - m.overturn_slope
        moving = (self.mode == WALK) | responding
        tipped = (
            moving
            & (steep > 0)
            & (rng.random(self.n) < m.overturn_rate_per_slope * np.maximum(steep, 0) * dt)
        )
        for i in np.flatnonzero(tipped):
            self._overturn(i, events)
        # recovery: fast with a neighbour to grasp, slow alone
        over = np.flatnonzero(self.mode == OVERTURNED)
        if len(over):
            tree = cKDTree(self.pos)
            for i in over:
                aided = len(tree.query_ball_point(self.pos[i], m.aid_range)) > 1
                mean = m.recovery_aided_mean if aided else m.recovery_self_mean
                if rng.random() < dt / mean:
                    self.mode[i] = WALK
                    events.append(self._event(ArenaEventKind.RECOVERY, [i]))
        # the goal
        arrived = self.arena.in_goal(self.pos) & ~self.reached_goal
        for i in np.flatnonzero(arrived):
            self.reached_goal[i] = True
            events.append(self._event(ArenaEventKind.REACHED_GOAL, [i]))

    def _overturn(self, i: int, events: list[Event]) -> None:
        self.mode[i] = OVERTURNED
        events.append(self._event(ArenaEventKind.OVERTURN, [i]))

    def _event(self, kind: ArenaEventKind, ids: list[int]) -> Event:
        p = self.pos[ids].mean(axis=0)
        return Event(kind, self.t, tuple(int(i) for i in ids), (float(p[0]), float(p[1])))
