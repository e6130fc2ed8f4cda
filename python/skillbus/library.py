"""``Library``: the skill library from Python, over the bus. Every store (replica) answers a
query; the latest version of each skill wins. Records are the library's serde form
(``{"skill": SkillDef, ...}``); ``skills()`` and ``applicable()`` return ``SkillDef``s."""

from __future__ import annotations

import time
from typing import Optional

import cbor2
import zenoh

from .bus import Bus
from .errors import NoResponder, RemoteError, Timeout
from .messages import SkillDef


class Library:
    def __init__(self, bus: Bus, timeout: float = 5.0):
        self.bus, self.timeout = bus, timeout

    def _ask(self, selector: str, schema: str) -> list:
        key = self.bus.key(selector)
        answers, errors = [], []
        start = time.monotonic()
        replies = self.bus.session.get(key, target=zenoh.QueryTarget.ALL,
                                       consolidation=zenoh.ConsolidationMode.NONE,
                                       timeout=self.timeout)
        for reply in replies:
            if reply.ok is not None:
                if str(reply.ok.encoding) == f"application/cbor;{schema}":
                    answers.append(cbor2.loads(reply.ok.payload.to_bytes()))
            else:
                message = reply.err.payload.to_string()
                if message != "Timeout":
                    errors.append(message)
        if answers:
            return answers
        if errors:
            raise RemoteError(key, "; ".join(errors))
        if time.monotonic() - start + 0.005 >= self.timeout:
            raise Timeout(key, self.timeout)
        raise NoResponder(key)

    def skills(self, env: Optional[str] = None) -> list:
        """The latest version of every active skill (of ``env``), by id."""
        latest, after = {}, None
        while True:
            params = ["limit=500"] + ([f"env={env}"] if env else []) + ([f"after={after}"] if after else [])
            pages = self._ask("library/skills?" + ";".join(params), "skillbus.SkillPage/v1")
            for page in pages:
                for record in page["skills"]:
                    s = SkillDef.from_wire(record["skill"])
                    if s.id not in latest or latest[s.id].version < s.version:
                        latest[s.id] = s
            after = next((p["next"] for p in pages if p["next"]), None)
            if after is None:
                return [latest[k] for k in sorted(latest)]

    def applicable(self, env: str, state, limit: int = 20) -> list:
        """``(SkillDef, score)`` of the skills whose initiation set holds ``state``, best first."""
        s = ",".join(repr(float(x)) for x in state)
        lists = self._ask(f"library/applicable/{env}?state={s};limit={limit}",
                          "skillbus.ApplicableList/v1")
        best = {}
        for lst in lists:
            for a in lst["skills"]:
                d = SkillDef.from_wire(a["record"]["skill"])
                if d.id not in best or best[d.id][0].version < d.version:
                    best[d.id] = (d, a["score"])
        return sorted(best.values(), key=lambda x: (-x[1], x[0].id))
