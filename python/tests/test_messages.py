"""Every dataclass of `skillbus.messages` has the fields of its Rust type (the JSON Schema
`skillbus schema --all` prints), and its CBOR round trip keeps the value."""

import dataclasses
import json
import subprocess

import pytest

import skillbus
from skillbus.messages import MESSAGES, VarSpec


@pytest.fixture(scope="module")
def schemas(skillbus_bin):
    out = subprocess.run([str(skillbus_bin), "schema", "--all"], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


@pytest.mark.parametrize("cls", MESSAGES, ids=lambda c: c.__name__)
def test_fields_match_the_rust_schema(schemas, cls):
    schema = schemas[cls.SCHEMA]
    rust = set(schema["properties"])
    python = {f.name for f in dataclasses.fields(cls)}
    assert python == rust, f"{cls.__name__}: Python {sorted(python)} vs Rust {sorted(rust)}"
    # Every field Rust requires is written (to_wire writes every field).
    assert set(schema.get("required", [])) <= python


def test_var_spec_matches_the_rust_schema(schemas):
    var = schemas["skillbus.EnvSpec/v1"]["$defs"]["VarSpec"]
    assert {f.name for f in dataclasses.fields(VarSpec)} == set(var["properties"])


def test_a_mismatch_is_caught(schemas):
    """The check above can fail: a dataclass with one field too many does not match."""

    @dataclasses.dataclass
    class Wrong(skillbus.Message):
        SCHEMA = "skillbus.Reset/v1"
        seed: int = 0
        extra: int = 0

    with pytest.raises(AssertionError):
        test_fields_match_the_rust_schema(schemas, Wrong)


def test_round_trips():
    t = skillbus.Transition(episode=3, t=7, state=[0.1, 0.2], action=2, reward=-1.0,
                            next_state=[0.15, 0.25], terminal=False, truncated=True)
    assert skillbus.Transition.decode(t.encode(), t.encoding()) == t
    c = skillbus.StepRequest(episode=1, t=0, action=[0.5, -0.25])
    assert skillbus.StepRequest.decode(c.encode()) == c
    with pytest.raises(skillbus.DecodeError):
        skillbus.Transition.decode(b"\xff", "application/cbor;skillbus.Transition/v1")
    with pytest.raises(skillbus.DecodeError):
        skillbus.Transition.decode(t.encode(), "application/cbor;skillbus.Reset/v1")
