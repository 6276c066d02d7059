"""A lab's insects fitted: known values recovered from simulated records, and records that
determine nothing named as such.

Tolerances: the response values within 15 % (issue #39) from a 600 s protocol of 24 insects,
whose fitted intervals are under +-7 %, the realised mean of 24 individuals' response
probabilities itself about +-7 % (Beta, concentration 4.5); the bout and meeting values from two
300 s TGI trials, each within its own 95 % interval and 30 % (the bout means, the neighbours'
gain and the stop share are fitted jointly: their intervals are +-25 to +-40 % on two trials),
the walking and turning values within their intervals and 15 % (+-10 to +-25 %);
``benchmarks/bench_fit_recovery.py`` prints the errors over more trials."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from arena_sim.model import InsectModel
from arena_sim.model_profile import load_profile
from arena_sim.world import DEFAULTS
from cyborg_common.contract import StimulusKind
from cyborg_common.parameter import from_values
from cyborg_test_common import FIXTURES
from cyborg_test_common.arena_factory import arena
from cyborg_test_common.response_protocol import response_protocol
from swarm_experiment.execution import run_trial
from swarm_experiment.fit_model import PROFILE, main
from swarm_experiment.fit_validation import matches
from swarm_experiment.metrics import RunData
from swarm_experiment.model_fit import fit_runs
from swarm_experiment.model_fit import overlaps as fitted_overlaps
from swarm_experiment.records import AppliedPulse

DEFAULT = from_values(InsectModel, DEFAULTS.load())
LONGER_WALKS = {"run_distance_low": 0.156 * 1.3, "run_distance_high": 0.256 * 1.3}


def fitted(fit) -> dict:
    return {v.name: v for v in fit.values}


def test_a_response_protocol_recovers_the_response_probability_and_the_table():
    truth = {"response_probability": 0.6, **LONGER_WALKS}
    run = response_protocol(600.0, seed=1, insects=24, **truth)
    got = fitted(fit_runs([run], DEFAULT, arena("open_field", 4.0)))
    for name in ("response_probability", *LONGER_WALKS):
        assert got[name].value == pytest.approx(truth[name], rel=0.15), name
    for name in ("turn_angle_low_deg", "turn_rate_high_deg_s", "run_speed_low"):
        assert got[name].value == pytest.approx(getattr(DEFAULT, name), rel=0.15), name
    assert got["response_probability"].events >= 1000


def test_runs_whose_stamps_round_differently_give_one_turning_estimate():
    speeds = 0.03 * np.exp(np.random.default_rng(2).normal(0, 0.3, 25))
    a = free_walkers(speeds, noise=0.4, tau=0.8)
    b = free_walkers(speeds, noise=0.4, tau=0.8, seed=3)
    b = replace(b, times=b.times * (1 + 1e-12))  # a clock a part in 10^12 fast
    assert np.median(np.diff(a.times)) != np.median(np.diff(b.times))  # in the last bits
    got = fitted(fit_runs([a, b], DEFAULT))
    assert got["turn_noise"].events == 50 and got["turn_tau"].value is not None


def test_a_swarm_trial_recovers_longer_rests_and_more_stops_at_meetings():
    truth = {"rest_bout_mean": 20.0, "contact_stop_probability": 0.8}
    changes = tuple((f"model.{k}", v) for k, v in truth.items())
    runs = [run_trial("tgi", seed, "paper", 300.0, stop_when_arrived=False, overrides=changes)
            for seed in (1, 2)]  # fmt: skip
    got = fitted(fit_runs(runs, DEFAULT, arena("paper")))
    for name, value in truth.items():
        v = got[name]
        assert v.low <= value <= v.high and v.value == pytest.approx(value, rel=0.3), v
    # a swarm trial's pulses come in trains: none isolated enough to show a whole response
    assert got["run_distance_low"].value is None


def free_walkers(speeds: np.ndarray, noise: float, tau: float, seed: int = 1) -> RunData:
    """Insects 2 m apart, each walking without a stop at its own speed (m/s), heading with an
    Ornstein-Uhlenbeck turn rate (rad/s, s); stepped at 10 ms, recorded at 50 ms with 1 mm and
    5 mRad of mocap noise, as the bridge records them."""
    rng = np.random.default_rng(seed)
    n, dt, every, steps = len(speeds), 0.01, 5, 60_000
    w, h = np.zeros(n), rng.uniform(-np.pi, np.pi, n)
    start = np.column_stack((np.arange(n) % 5 * 2.0, np.arange(n) // 5 * 2.0))
    p, rows = start.copy(), []
    for k in range(1, steps + 1):
        w += -w * dt / tau + noise * math.sqrt(2 * dt / tau) * rng.normal(size=n)
        h += w * dt
        p += speeds[:, None] * np.column_stack((np.cos(h), np.sin(h))) * dt
        if k % every == 0:
            rows.append((k * dt, p.copy(), h.copy()))
    times = np.array([t for t, _, _ in rows])
    xy = np.array([q for _, q, _ in rows]) + rng.normal(0, 0.001, (len(rows), n, 2))
    heading = np.array([q for _, _, q in rows]) + rng.normal(0, 0.005, (len(rows), n))
    tracked = np.ones((len(rows), n), dtype=bool)
    return RunData("tgi", seed, np.arange(n), 0, times, xy[..., 0], xy[..., 1], tracked,
                   (0.0, 0.0, 0.1), heading=heading)  # fmt: skip


def test_free_walkers_speeds_and_turning_noise_are_recovered():
    speeds = 0.03 * np.exp(np.random.default_rng(2).normal(0, 0.3, 25))
    got = fitted(fit_runs([free_walkers(speeds, noise=0.4, tau=0.8)], DEFAULT))
    assert got["walk_speed_median"].value == pytest.approx(np.median(speeds), rel=0.03)
    q1, q3 = np.percentile(np.log(speeds), [25, 75])
    assert got["walk_speed_sigma"].value == pytest.approx((q3 - q1) / 1.349, rel=0.05)
    for name, value in (("turn_noise", 0.4), ("turn_tau", 0.8)):
        v = got[name]
        assert v.events == 25 and v.low <= value <= v.high, v
        assert v.value == pytest.approx(value, rel=0.1), v


def test_swarm_trials_recover_faster_walkers_a_quicker_noisier_turn_and_the_neighbours_gain():
    truth = {"walk_speed_median": 0.04, "turn_noise": 0.45, "turn_tau": 0.6}
    truth["neighbour_rest_gain"] = 1.5  # three times the default's
    changes = tuple((f"model.{k}", v) for k, v in truth.items())
    runs = [run_trial("tgi", seed, "paper", 300.0, stop_when_arrived=False, overrides=changes)
            for seed in (1, 2)]  # fmt: skip
    got = fitted(fit_runs(runs, DEFAULT, arena("paper")))
    for name, value in truth.items():  # two trials: 20 to 35 insects walk freely long enough
        v = got[name]
        assert v.low <= value <= v.high and v.value == pytest.approx(value, rel=0.15), v
    walks = got["walk_bout_mean"]  # unchanged, and not biased by the gain fitted beside it
    assert walks.low <= DEFAULT.walk_bout_mean <= walks.high
    assert walks.value == pytest.approx(DEFAULT.walk_bout_mean, rel=0.3)


def test_records_without_pulses_or_with_lost_bodies_determine_less_and_never_nan():
    quiet = response_protocol(120.0, seed=2, insects=6, period=1e9)
    assert not quiet.applied
    quiet.tracked[400:700, 2] = False  # a marker lost for 15 s
    quiet.x[400:700, 2] = math.nan
    got = fitted(fit_runs([quiet], DEFAULT))  # no arena: no shelter, no ground counted
    for v in got.values():
        assert v.value is None or math.isfinite(v.value), v
    for name in ("response_probability", "turn_angle_low_deg", "run_distance_high"):
        assert got[name].value is None and got[name].events == 0


def test_a_bag_rosbag2_wrote_without_swarm_states_is_refused_with_what_to_record(tmp_path, capsys):
    code = main([str(FIXTURES / "rosbag2" / "mcap_talker"), "--out", str(tmp_path / "fit")])
    assert code != 0 and "/swarm/state" in capsys.readouterr().err
    assert not (tmp_path / "fit" / PROFILE).exists()


def test_the_loop_closed_on_a_batch_fits_its_trials_reruns_it_and_sets_them_side_by_side(
    tmp_path, capsys
):
    from swarm_experiment.batch import main as batch

    origin = tmp_path / "batch"
    batch(["--trials", "2", "--algorithms", "tgi", "--duration", "60", "--jobs", "0",
           "--out", str(origin)])  # fmt: skip
    out = tmp_path / "validation"
    assert main(["--batch", str(origin), "--out", str(out), "--jobs", "0"]) == 0
    assert load_profile(str(out / PROFILE))  # the records determined some values
    rerun = json.loads((out / "batch" / "summary.json").read_text())
    assert "--model" in rerun["made_by"]["command"]  # the batch ran again with the fit
    assert len(rerun["algorithms"]["tgi"]["runs"]) == 2
    page = (out / "validation.md").read_text()
    assert "| tgi | `entanglements` |" in page and "predictions match" in page
    # a batch that no longer reproduces is refused, not validated
    summary = json.loads((origin / "summary.json").read_text())
    summary["algorithms"]["tgi"]["runs"][1]["entanglements"] += 1
    (origin / "summary.json").write_text(json.dumps(summary))
    capsys.readouterr()
    assert main(["--batch", str(origin), "--out", str(tmp_path / "again"), "--jobs", "0"]) != 0
    assert "does not reproduce" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # neither bags nor a batch: a usage error
        main(["--out", str(tmp_path / "none")])


def test_a_prediction_matches_within_one_standard_deviation_of_the_original_trials():
    original = np.array([1.0, 3.0])  # mean 2, sd 1
    assert matches(original, np.array([2.9, 3.1]))
    assert not matches(original, np.array([3.2, 3.2]))
    assert matches(original, np.array([])) is None


def test_bodies_overlapping_are_counted_with_what_came_before_each():
    """One insect walks onto another that has stopped and lies on it for 3 s, is pulled off, and
    after a pulse lies on it again; a third walks alone: two episodes, the second preceded by
    the pulse, neither by both walking."""
    t = np.arange(0.0, 20.0, 0.1)
    n = len(t)
    x = np.column_stack((np.zeros(n), np.full(n, 0.5), np.full(n, 2.0)))
    y = np.column_stack((np.zeros(n), np.zeros(n), np.linspace(0, 0.5, n)))
    x[:, 0] = np.minimum(t * 0.05, 0.5)  # reaches the other at 10 s, walking
    x[:, 1] = np.where(t < 5.0, 0.3 + t * 0.04, 0.5)  # walks until it stops there
    apart = ((t > 12.0) & (t < 14.0)) | (t > 16.5)
    x[apart, 0] = 0.3  # pulled apart, then together again from 14 s
    tracked = np.ones((n, 3), dtype=bool)
    heading = np.zeros((n, 3))
    run = RunData("tgi", 1, np.arange(3), 0, t, x, y, tracked, (0.0, 0.0, 0.1), heading=heading)
    run.applied.append(AppliedPulse(13.5, 1, 0.5, int(StimulusKind.LEFT), 2.0))
    o = fitted_overlaps([run])
    assert o.episodes == 2 and o.insect_hours == pytest.approx(3 * 19.9 / 3600, rel=0.01)
    assert (o.pulsed.value, o.pulsed.events) == (0.5, 2)
    assert (o.both_walking.value, o.both_walking.events) == (0.0, 2)
    assert o.runs_without_headings == 0
    blind = fitted_overlaps([replace(run, heading=None)])
    assert blind.episodes == 0 and blind.runs_without_headings == 1
    assert math.isnan(blind.pulsed.value)


def test_a_rest_a_pulse_ends_is_not_counted_as_ending_by_itself():
    # Four insects rest, and only pulses end their rests: each pulse is followed 0.05 s later by
    # a 5 s walk. The motion is measured over centred windows, so the walk shows half a window
    # before it starts; were that counted as undisturbed, every pulse would end a rest.
    n, dt = 4, 0.1
    times = np.arange(0.0, 600.0, dt)
    pulses = [AppliedPulse(t, cid, 0.2, int(StimulusKind.ACCELERATE), 2.0)
              for cid in range(n) for t in np.arange(20.0 + 3 * cid, 590.0, 30.0)]  # fmt: skip
    speed = np.zeros((len(times), n))
    for p in pulses:
        speed[(times >= p.time + 0.05) & (times < p.time + 5.05), p.cyborg_id] = 0.03
    x = np.cumsum(speed * dt, axis=0) + np.arange(n) * 2.0
    y = np.zeros_like(x) + np.random.default_rng(1).normal(0, 0.001, x.shape)
    x += np.random.default_rng(2).normal(0, 0.001, x.shape)
    run = RunData("tgi", 1, np.arange(n), 0, times, x, y, np.ones_like(x, dtype=bool),
                  (0.0, 0.0, 0.1), applied=pulses)  # fmt: skip
    got = fitted(fit_runs([run], DEFAULT))["rest_bout_mean"]
    assert got.events == 0 and got.value is None, got  # no rest ended undisturbed
