"""swarm_experiment.report: what a report takes from the bag alone."""

from __future__ import annotations

from types import SimpleNamespace

from arena_sim.arena import load_arena
from swarm_experiment.report import recorded_arena


def bag_saying(**custom_data: str) -> SimpleNamespace:
    return SimpleNamespace(custom_data=custom_data)


def test_the_runs_arena_is_drawn_when_this_machine_has_it(capsys):
    arena = recorded_arena(bag_saying(arena="random:4"))
    assert arena is not None and arena.rocks == load_arena("random:4").rocks
    assert recorded_arena(bag_saying(algorithm="tgi")) is None  # a real run names none
    assert recorded_arena(bag_saying(arena="/elsewhere/lab_field.yaml")) is None
    assert "the run's arena is not drawn" in capsys.readouterr().err


class ListedBag:
    """A bag's reading API over listed (topic, message) pairs, in order."""

    def __init__(self, messages: list[tuple[str, object]], **custom_data: str):
        self.path, self.custom_data, self._messages = "listed", custom_data, messages
        self.topics = {
            "/swarm/state": SimpleNamespace(msgtype="cyborg_msgs/msg/SwarmState"),
            "/radio/applied": SimpleNamespace(msgtype="cyborg_msgs/msg/Stimulus"),
        }

    def require(self, topics: list[str]) -> None:
        assert set(topics) <= set(self.topics)

    def records(self, topics: list[str]):
        return (SimpleNamespace(topic=t, msg=m) for t, m in self._messages if t in topics)

    def deserialize(self, record):
        return record.msg


def stamped(t: float) -> SimpleNamespace:
    return SimpleNamespace(stamp=SimpleNamespace(sec=int(t), nanosec=round((t % 1) * 1e9)))


def test_a_run_is_measured_over_its_declared_duration_not_the_shutdown_tail():
    from swarm_experiment.report import run_from_bag

    def state(t: float) -> SimpleNamespace:
        return SimpleNamespace(
            header=stamped(t), id=[0, 1], role=[0, 1], tracked=[True, True], x=[0.0, 1.0],
            y=[0.0, 0.0],
        )  # fmt: skip

    def pulse(t: float) -> SimpleNamespace:
        return SimpleNamespace(header=stamped(t), cyborg_id=1, duration=0.5, kind=2)

    messages = [("/swarm/state", state(0.5 + 0.5 * k)) for k in range(30)]  # 0.5 ... 15 s
    messages += [("/radio/applied", pulse(t)) for t in (3.0, 10.4, 12.0)]
    goal = (3.0, 1.0, 0.4)
    declared = run_from_bag(ListedBag(messages, duration_s="10.0"), goal, "tgi", 1)
    assert declared.times[-1] == 10.5 and [p.time for p in declared.applied] == [3.0, 10.4]
    undeclared = run_from_bag(ListedBag(messages), goal, "tgi", 1)
    assert undeclared.times[-1] == 15.0 and len(undeclared.applied) == 3


def test_a_run_whose_radio_never_connected_says_so_at_the_top_of_its_report(tmp_path):
    from swarm_experiment.report import run_from_bag, write_report

    def state(t: float) -> SimpleNamespace:
        return SimpleNamespace(
            header=stamped(t), id=[0, 1], role=[0, 1], tracked=[True, True], x=[0.2, 0.4],
            y=[0.2, 0.2],
        )  # fmt: skip

    def status(link: int) -> SimpleNamespace:
        return SimpleNamespace(header=stamped(1.0), cyborg_id=1, link_state=link)

    states = [("/swarm/state", state(0.5 * k)) for k in range(1, 20)]
    goal = (3.0, 1.0, 0.4)
    for links, warned in (([0, 2, 2], "the radio never connected"), ([0, 1, 2], None)):
        messages = states + [("/radio/status", status(link)) for link in links]
        run = run_from_bag(ListedBag(messages), goal, "tgi", 1)
        assert run.radio_linked is (warned is None)
        write_report(run, tmp_path / str(links))
        head = (tmp_path / str(links) / "report.md").read_text().split("| metric")[0]
        assert (warned in head) if warned else "Warning" not in head
    unrecorded = run_from_bag(ListedBag(states), goal, "tgi", 1)  # no /radio/status at all
    assert unrecorded.radio_linked is None
    write_report(unrecorded, tmp_path / "none")
    head = (tmp_path / "none" / "report.md").read_text().split("| metric")[0]
    assert "no /radio/status and no applied pulse were recorded" in head
