"""Every contract enum of cyborg_common.contract against the constants of its generated message
class: a .msg change that the cores did not follow fails here.
"""

from __future__ import annotations

from enum import IntEnum

import pytest

from cyborg_common import contract
from cyborg_msgs.msg import ArenaEvent, BackpackStatus, PlanRound, Stimulus, SwarmState

# enum -> (message class, prefix of its constants)
CASES = {
    contract.StimulusKind: (Stimulus, "KIND_"),
    contract.PlanMode: (PlanRound, "MODE_"),
    contract.Role: (SwarmState, "ROLE_"),
    contract.Condition: (SwarmState, "CONDITION_"),
    contract.LinkState: (BackpackStatus, "LINK_"),
    contract.ArenaEventKind: (ArenaEvent, ""),
}
WIRE = {contract.Channel}  # the radio protocol's channel byte: no message's constants


def message_constants(cls: type, prefix: str) -> dict[str, int]:
    names = [n for n in dir(cls) if n.isupper() and n.startswith(prefix) and not n.startswith("_")]
    return {n[len(prefix) :]: getattr(cls, n) for n in names if isinstance(getattr(cls, n), int)}


@pytest.mark.parametrize("enum", list(CASES), ids=lambda e: e.__name__)
def test_enum_matches_the_message_constants(enum: type[IntEnum]):
    msg, prefix = CASES[enum]
    assert {m.name: int(m) for m in enum} == message_constants(msg, prefix)


def test_every_contract_enum_is_checked():
    enums = {
        v
        for v in vars(contract).values()
        if isinstance(v, type) and issubclass(v, IntEnum) and v is not IntEnum
    }
    assert enums == set(CASES) | WIRE


def test_steered_modes_are_the_modes_with_a_desired_motion():
    assert {
        contract.PlanMode.MOVE_TOWARD_CROWD,
        contract.PlanMode.GO_TO_GOAL,
        contract.PlanMode.FLOCK,
    } == contract.STEERED_MODES


def test_each_stimulus_kind_goes_out_on_the_channel_that_evokes_its_motion():
    from backpack_radio.driver import CHANNEL_OF

    assert CHANNEL_OF == {
        contract.StimulusKind.LEFT: contract.Channel.TURN_LEFT,  # the right antenna
        contract.StimulusKind.RIGHT: contract.Channel.TURN_RIGHT,  # the left antenna
        contract.StimulusKind.ACCELERATE: contract.Channel.CERCI,
    }
