"""config/model_space.yaml: every insect model parameter has a source or an assumption with a
range (or is fixed, with the reason), and the loader refuses a space that lacks one."""

from __future__ import annotations

import dataclasses
import re

import pytest
import yaml

from arena_sim.model import InsectModel
from arena_sim.model_space import load_model_space
from cyborg_common.config import ConfigError, config_dir
from cyborg_test_common.arena_factory import model

SPACE = config_dir() / "model_space.yaml"


def test_every_model_parameter_has_a_source_or_an_assumption_with_a_range():
    space = load_model_space(model())
    assert list(space) == [f.name for f in dataclasses.fields(InsectModel)]
    varied = [d for d in space.values() if d.kind != "fixed"]
    assert len(varied) >= 60 and all(d.low < d.high for d in varied)
    assert {d.kind for d in space.values()} == {"source", "assumption", "fixed"}


def test_what_arena_sim_yaml_calls_an_assumption_is_one_in_the_space():
    fields = {f.name for f in dataclasses.fields(InsectModel)}
    text = (config_dir() / "arena_sim.yaml").read_text()
    assumed = {m for m in re.findall(r"^\s+(\w+):.*ASSUMPTION", text, re.M) if m in fields}
    space = load_model_space(model())
    assert len(assumed) >= 10
    assert {name for name in assumed if space[name].kind != "assumption"} == set()


def space_with(tmp_path, name: str, entry: dict | None):
    """The committed space with ``name``'s entry replaced (None: removed), as a file."""
    doc = yaml.safe_load(SPACE.read_text())
    if entry is None:
        del doc["model_space"][name]
    else:
        doc["model_space"][name] = entry
    path = tmp_path / "model_space.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize(
    ("name", "entry", "complaint"),
    [
        ("free_climb_rate", None, "missing: free_climb_rate"),
        ("turn_noise", {"range": [0.1, 0.6]}, "exactly one of"),
        ("turn_noise", {"range": [0.1, 0.6], "source": "a", "assumption": "b"}, "exactly one"),
        ("turn_noise", {"assumption": "no range"}, "needs a range"),
        ("turn_noise", {"range": [0.4, 0.6], "assumption": "r"}, "leaves out its default"),
        ("turn_noise", {"range": [0.6, 0.1], "assumption": "r"}, "not a finite interval"),
        ("response_probability", {"range": [0.5, 1.0], "assumption": "r"}, "is refused"),
        ("max_amplitude", {"fixed": "hardware", "range": [1.0, 2.5]}, "has no range"),
    ],
)
def test_a_space_without_a_reason_or_a_range_that_fits_is_refused(tmp_path, name, entry, complaint):
    with pytest.raises(ConfigError, match=complaint):
        load_model_space(model(), space_with(tmp_path, name, entry))


def test_an_entry_for_no_model_parameter_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="not model parameters: stride_length"):
        load_model_space(model(), space_with(tmp_path, "stride_length", {"fixed": "x"}))
