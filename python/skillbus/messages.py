"""Typed bus messages: dataclasses with the fields of the Rust types, in their serde form.

Payloads are CBOR; the Zenoh encoding names the schema, ``application/cbor;skillbus.<Type>/v<N>``.
Rust enums travel externally tagged: an action is ``{"Discrete": 3}`` or
``{"Continuous": [0.1, 0.2]}``. ``tests/test_messages.py`` checks every dataclass here against
the JSON Schema the Rust side prints (``skillbus schema --all``), so the two cannot drift apart.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar, Optional, Union

import cbor2

from .errors import DecodeError

Action = Union[int, list]
"""A discrete action index, or a continuous action vector (list of floats)."""


def action_to_wire(a: Action) -> dict:
    if isinstance(a, (list, tuple)):
        return {"Continuous": [float(x) for x in a]}
    return {"Discrete": int(a)}


def action_from_wire(v: dict) -> Action:
    if "Discrete" in v:
        return int(v["Discrete"])
    if "Continuous" in v:
        return [float(x) for x in v["Continuous"]]
    raise ValueError(f"not an action: {v!r}")


class Message:
    """A bus message: ``SCHEMA`` names it; ``to_wire``/``from_wire`` give its serde form."""

    SCHEMA: ClassVar[str]

    def to_wire(self) -> dict:
        return dataclasses.asdict(self)

    @classmethod
    def from_wire(cls, v: dict):
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v[k] for k in names if k in v})

    @classmethod
    def encoding(cls) -> str:
        return f"application/cbor;{cls.SCHEMA}"

    def encode(self) -> bytes:
        return cbor2.dumps(self.to_wire())

    @classmethod
    def decode(cls, data: bytes, encoding: Optional[str] = None, key: str = "?"):
        if encoding is not None and encoding != cls.encoding():
            raise DecodeError(key, f"expected {cls.encoding()}, got {encoding}")
        try:
            return cls.from_wire(cbor2.loads(data))
        except Exception as e:  # cbor2 raises several kinds
            raise DecodeError(key, f"not a {cls.SCHEMA}: {e}") from e


@dataclass
class VarSpec:
    """One state variable (or action component) and its bounds."""

    name: str
    low: float
    high: float


@dataclass
class EnvSpec(Message):
    """What an environment declares: its variables, actions, abstractions and geometry."""

    SCHEMA: ClassVar[str] = "skillbus.EnvSpec/v1"
    kind: str
    variables: list
    actions: dict
    abstractions: list = field(default_factory=list)
    geometry: Optional[dict] = None
    max_steps: Optional[int] = None
    dt: Optional[float] = None
    envs: int = 1
    """Environments (slots) behind this spec: a simulator serving ``--envs N`` has N."""

    def to_wire(self) -> dict:
        v = dataclasses.asdict(self)
        v["variables"] = [dataclasses.asdict(x) if isinstance(x, VarSpec) else x for x in self.variables]
        return v

    @classmethod
    def from_wire(cls, v: dict) -> "EnvSpec":
        s = super().from_wire(v)
        s.variables = [VarSpec(**x) for x in v["variables"]]
        return s

    @staticmethod
    def discrete(names: list) -> dict:
        """A discrete action space with these action names."""
        return {"Discrete": {"names": list(names)}}

    @staticmethod
    def continuous(dims: list) -> dict:
        """A continuous action space, one ``VarSpec`` per component."""
        return {"Continuous": {"dims": [dataclasses.asdict(d) for d in dims]}}


@dataclass
class Reset(Message):
    SCHEMA: ClassVar[str] = "skillbus.Reset/v1"
    seed: Optional[int] = None


@dataclass
class Observation(Message):
    SCHEMA: ClassVar[str] = "skillbus.Observation/v1"
    episode: int
    state: list


@dataclass
class StepRequest(Message):
    SCHEMA: ClassVar[str] = "skillbus.StepRequest/v1"
    episode: int
    t: int
    action: Any

    def to_wire(self) -> dict:
        return {"episode": self.episode, "t": self.t, "action": action_to_wire(self.action)}

    @classmethod
    def from_wire(cls, v: dict) -> "StepRequest":
        return cls(episode=v["episode"], t=v["t"], action=action_from_wire(v["action"]))


@dataclass
class Transition(Message):
    """One step: ``state --action--> next_state`` with its reward."""

    SCHEMA: ClassVar[str] = "skillbus.Transition/v1"
    episode: int
    t: int
    state: list
    action: Any
    reward: float
    next_state: list
    terminal: bool
    truncated: bool

    def to_wire(self) -> dict:
        v = dataclasses.asdict(self)
        v["action"] = action_to_wire(self.action)
        v["state"] = [float(x) for x in self.state]
        v["next_state"] = [float(x) for x in self.next_state]
        v["reward"] = float(self.reward)
        return v

    @classmethod
    def from_wire(cls, v: dict) -> "Transition":
        t = super().from_wire(v)
        t.action = action_from_wire(v["action"])
        return t

    @property
    def done(self) -> bool:
        return self.terminal or self.truncated


@dataclass
class Trajectory(Message):
    SCHEMA: ClassVar[str] = "skillbus.Trajectory/v1"
    id: str
    source: str
    env: str
    states: list
    actions: list
    rewards: list
    terminal: bool
    modes: list = field(default_factory=list)

    def to_wire(self) -> dict:
        v = dataclasses.asdict(self)
        v["actions"] = [action_to_wire(a) for a in self.actions]
        return v

    @classmethod
    def from_wire(cls, v: dict) -> "Trajectory":
        t = super().from_wire(v)
        t.actions = [action_from_wire(a) for a in v["actions"]]
        return t


@dataclass
class EpisodeStat(Message):
    SCHEMA: ClassVar[str] = "skillbus.EpisodeStat/v1"
    agent: str
    run: int
    episode: int
    ret: float
    steps: int
    options_used: list = field(default_factory=list)
    interrupted: int = 0
    """Attempts a lost simulator cut short before this episode completed."""


@dataclass
class ProcessInfo(Message):
    SCHEMA: ClassVar[str] = "skillbus.ProcessInfo/v1"
    role: str
    instance: str
    host: str
    pid: int
    started_ms: int
    version: str
    serves: list = field(default_factory=list)


@dataclass
class SkillDef(Message):
    """A skill as the library stores it; the nested parts (abstraction, policy, initiation
    classifier, termination, provenance) stay in their serde form."""

    SCHEMA: ClassVar[str] = "skillbus.SkillDef/v1"
    id: str
    name: str
    version: int
    env: str
    abstraction: dict
    policy: dict
    initiation: dict
    termination: Any
    parent: Optional[str]
    tags: list
    provenance: dict
    created_ms: int
    replay: Optional[dict] = None


@dataclass
class BatchRequest(Message):
    """Slots of a vector environment reset and stepped in one request (``sim/{env}/batch``).

    ``resets`` is a list of ``{"slot": k, "seed": s}``; ``steps`` holds columns: ``slots``,
    ``episodes``, ``ts`` (where each slot's episode is) and ``actions``, either
    ``{"Discrete": [a, …]}`` or ``{"Continuous": {"dims": d, "values": [row after row]}}``.
    """

    SCHEMA: ClassVar[str] = "skillbus.BatchRequest/v1"
    resets: list = field(default_factory=list)
    steps: dict = field(default_factory=lambda: {"slots": [], "episodes": [], "ts": [],
                                                 "actions": {"Discrete": []}})


@dataclass
class BatchReply(Message):
    """The reply to a ``BatchRequest``: ``observations`` of the reset slots
    (``{"slot": k, "observation": {"episode": e, "state": [...]}}``), the stepped slots'
    transitions as columns in ``steps`` (``dims``, ``slots``, ``episodes``, ``ts``, ``states``,
    ``actions``, ``rewards``, ``next_states``, ``terminal``, ``truncated``; states row after row),
    and ``refused`` slots with their reasons."""

    SCHEMA: ClassVar[str] = "skillbus.BatchReply/v1"
    observations: list = field(default_factory=list)
    steps: dict = field(default_factory=dict)
    refused: list = field(default_factory=list)


MESSAGES = [EnvSpec, Reset, Observation, StepRequest, Transition, Trajectory,
            EpisodeStat, ProcessInfo, SkillDef, BatchRequest, BatchReply]
"""Every typed message of this module (checked against the Rust schemas by the tests)."""
