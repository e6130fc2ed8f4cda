"""skillbus for Python: the bus, its messages, the skill library, presence, and Gymnasium
environments both ways (``skillbus.gym``). Pure Python over eclipse-zenoh and cbor2."""

from .bus import Bus, Presence
from .errors import DecodeError, NoResponder, RemoteError, SkillbusError, Timeout
from .messages import (BatchReply, BatchRequest, EnvSpec, EpisodeStat, Message, Observation, ProcessInfo, Reset, SkillDef,
                       StepRequest, Trajectory, Transition, VarSpec)

__all__ = ["Bus", "Presence", "DecodeError", "NoResponder", "RemoteError", "SkillbusError",
           "Timeout", "BatchReply", "BatchRequest", "EnvSpec", "EpisodeStat", "Message", "Observation", "ProcessInfo", "Reset",
           "SkillDef", "StepRequest", "Trajectory", "Transition", "VarSpec"]
