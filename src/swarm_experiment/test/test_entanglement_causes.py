"""What precedes an entanglement: each pulse in contact's outcome on tracks with known answers,
the episodes by onset state agreeing with a trial's own metrics, a lab's bag of per-body poses
giving what its run gives, and inputs without swarm states refused."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cyborg_test_common import FIXTURES
from cyborg_test_common.lab_bag import at_step_times, write_lab_bag
from swarm_experiment.entanglement import Episode
from swarm_experiment.entanglement_causes import (
    ALREADY_OVERLAPPING,
    OVERLAPPED,
    SEPARATED,
    STILL_CLOSE,
    Causes,
    causes,
    causes_markdown,
    contact_outcomes,
    main,
    nearest_neighbour,
    onset_states,
)
from swarm_experiment.execution import run_trial
from swarm_experiment.metrics import compute_metrics

TIMES = np.arange(0.0, 20.0, 0.1)  # s


def pair(apart_from: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cyborg 1 lies 3 cm from cyborg 0 until ``apart_from`` s, then 30 cm away; cyborg 2 is
    far from both throughout."""
    x = np.column_stack(
        (np.zeros(len(TIMES)), np.where(apart_from > TIMES, 0.03, 0.3), np.full(len(TIMES), 2.0))
    )
    return x, np.zeros_like(x), np.ones(x.shape, dtype=bool)


def test_the_nearest_neighbour_is_unknown_for_an_untracked_cyborg_and_infinite_when_alone():
    x, y, tracked = pair(math.inf)
    tracked[5, 1] = False
    tracked[6, 1:] = False
    nearest = nearest_neighbour(x, y, tracked)
    assert np.allclose(nearest[0], [0.03, 0.03, 1.97])
    assert math.isnan(nearest[5, 1]) and nearest[5, 0] == 2.0  # the unseen one is no neighbour
    assert math.isinf(nearest[6, 0]) and np.isnan(nearest[6, 1:]).all()


def test_a_pulse_in_contact_ends_separated_overlapped_still_close_or_while_overlapping():
    x, y, tracked = pair(apart_from=3.0)  # parted 3 s after a pulse at 0 s
    ids = np.array([7, 8, 9])
    nearest = nearest_neighbour(x, y, tracked)
    pulses = [(0.0, 8), (0.0, 9), (-1.0, 8), (0.0, 99)]  # in contact, alone, before, unknown
    assert contact_outcomes(TIMES, nearest, ids, pulses, []) == [SEPARATED]
    on_top = Episode(1.0, 2.0, (7, 8), (True, False))  # an overlap before they parted
    assert contact_outcomes(TIMES, nearest, ids, [(0.0, 8), (0.0, 7)], [on_top]) == [OVERLAPPED] * 2
    late = Episode(5.0, 6.0, (7, 8), (True, False))  # after they parted
    assert contact_outcomes(TIMES, nearest, ids, [(0.0, 8)], [late]) == [SEPARATED]
    assert contact_outcomes(TIMES, nearest, ids, [(1.5, 8)], [on_top]) == [ALREADY_OVERLAPPING]
    x, y, tracked = pair(apart_from=10.0)  # parted only after the response's 6 s
    nearest = nearest_neighbour(x, y, tracked)
    assert contact_outcomes(TIMES, nearest, ids, [(0.0, 8)], []) == [STILL_CLOSE]
    tracked[:, 1] = False  # its marker lost: nothing known, so no pulse in contact
    assert contact_outcomes(TIMES, nearest_neighbour(x, y, tracked), ids, [(0.0, 8)], []) == []


@pytest.fixture(scope="module")
def boids_run():
    """A minute of BOIDS, its marker at 20 Hz (a lab's mocap, as a bag holds it)."""
    return at_step_times(run_trial("boids", 2, "paper", 60.0, stop_when_arrived=False))


def test_a_trials_episodes_by_onset_state_add_up_to_its_metrics(boids_run):
    run = boids_run
    metrics = compute_metrics(run)
    c = causes(run)
    assert sum(c.close) == metrics["entanglements"] > 0
    assert c.close[1] + c.close[2] == metrics["entanglements_stimulated"]
    assert c.overlapping is not None and sum(c.overlapping) == metrics["entanglements_overlapping"]
    assert c.follower_pulses == sum(1 for p in run.applied if p.cyborg_id != run.leader_id)
    assert 0 < sum(c.contact.values()) <= c.follower_pulses


def test_a_labs_bag_of_poses_and_pulses_gives_what_its_run_gives(tmp_path, boids_run):
    """A lab's recording (per-body poses, no /swarm/state) read through the bridge's rule."""
    write_lab_bag(tmp_path / "lab", boids_run)
    assert main([str(tmp_path / "lab"), "--out", str(tmp_path / "causes")]) == 0
    (read,) = json.loads((tmp_path / "causes" / "causes.json").read_text())["algorithms"].values()
    own = causes(boids_run)
    assert read[0]["close"] == list(own.close) and read[0]["overlapping"] == list(own.overlapping)
    assert read[0]["follower_pulses"] == own.follower_pulses
    # states rebuilt by the estimator from the poses: a pulse or two may fall otherwise
    in_contact = sum(own.contact.values())
    assert abs(sum(read[0]["contact"].values()) - in_contact) <= 0.05 * in_contact


def test_the_page_sets_what_the_safety_finding_asks_beside_each_count():
    def trial(algorithm: str, close: tuple[int, int, int]) -> Causes:
        outcomes = {SEPARATED: 3, OVERLAPPED: 1, STILL_CLOSE: 0, ALREADY_OVERLAPPING: 0}
        return Causes(algorithm, close, (0, 1, 1), 100, outcomes)

    page = causes_markdown(
        {
            "tgi": [trial("tgi", (4, 2, 0)), trial("tgi", (2, 2, 0))],
            "boids": [trial("boids", (0, 0, 5))],
        },
        "entanglement_causes --test",
    )
    assert "| markers under 6 cm | 1.00 | 0.40 | 0.60 |" in page  # (5 / 5, 2 / 5, 3 / 5)
    assert "| pulses in contact: separated | 0.75 [0.75, 0.75] |" in page
    assert onset_states(
        [Episode(0, 1, (1, 2), (True, True)), Episode(0, 1, (1, 3), (False, True))]
    ) == (0, 1, 1)


def test_runs_without_swarm_states_or_a_batch_without_its_summary_are_refused(tmp_path, capsys):
    assert main([str(FIXTURES / "rosbag2" / "mcap_talker"), "--out", str(tmp_path / "a")]) != 0
    assert "/swarm/state" in capsys.readouterr().err
    assert main(["--batch", str(tmp_path), "--out", str(tmp_path / "b")]) != 0
    assert "summary.json" in capsys.readouterr().err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()
