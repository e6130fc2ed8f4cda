"""Gymnasium both ways.

* ``RemoteEnv(name)``: any skillbus simulator (``skillbus sim pinball``, a Red Room, an env
  served from Python) as a ``gymnasium.Env``, its spaces from the environment's ``EnvSpec``.
* ``RemoteVectorEnv(name)``: a simulator serving ``--envs N`` as a
  ``gymnasium.vector.VectorEnv``, all N stepped in one request.
* ``serve_env(env, name)``: any Gymnasium environment served on the bus as the Rust simulators
  are (``sim/{name}/spec``, ``reset``, ``step``, and each transition published on
  ``sim/{name}/transitions``), so the Rust learners (``skillbus agent chaining --env NAME``)
  run on it. Steps out of turn are refused, as the Rust simulators refuse them.
"""

from __future__ import annotations

import threading
from typing import Optional

import gymnasium
import numpy as np

from .bus import Bus
from .errors import RemoteError
from .messages import (BatchReply, BatchRequest, EnvSpec, Observation, Reset, StepRequest,
                       Transition, VarSpec)


def spaces(spec: EnvSpec):
    """The observation and action spaces of ``spec``."""
    low = np.array([v.low for v in spec.variables], dtype=np.float64)
    high = np.array([v.high for v in spec.variables], dtype=np.float64)
    obs = gymnasium.spaces.Box(low=low, high=high, dtype=np.float64)
    if "Discrete" in spec.actions:
        act = gymnasium.spaces.Discrete(len(spec.actions["Discrete"]["names"]))
    else:
        dims = spec.actions["Continuous"]["dims"]
        act = gymnasium.spaces.Box(low=np.array([d["low"] for d in dims], dtype=np.float64),
                                   high=np.array([d["high"] for d in dims], dtype=np.float64),
                                   dtype=np.float64)
    return obs, act


class RemoteEnv(gymnasium.Env):
    """A skillbus simulator as a Gymnasium environment.

    ``reset(seed=s)`` resets the simulator with seed ``s``; without one, with a seed drawn from
    the environment's ``np_random`` (so a seeded Gymnasium run is reproducible). Errors of the
    simulator raise the client's typed exceptions (``RemoteError``, ``Timeout``).
    """

    metadata = {"render_modes": []}

    def __init__(self, name: str, bus: Optional[Bus] = None, wait: float = 10.0,
                 timeout: float = 5.0):
        self._own = bus is None
        self.bus = bus or Bus()
        self.name, self.timeout = name, timeout
        self.env_spec: EnvSpec = self.bus.get_waiting(f"sim/{name}/spec", EnvSpec, wait=wait,
                                                      timeout=timeout)
        self.observation_space, self.action_space = spaces(self.env_spec)
        self._reset_q = self.bus.querier(f"sim/{name}/reset", Observation, timeout)
        self._step_q = self.bus.querier(f"sim/{name}/step", Transition, timeout)
        self._cursor = None
        self.episode: Optional[int] = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(0, 2**63 - 1))
        obs = self._reset_q.call(Reset(seed=seed))
        self._cursor = (obs.episode, 0)
        # The simulator's episode counter differs between two resets with one seed, so it is
        # an attribute, not part of `info` (which a seeded run must reproduce).
        self.episode = obs.episode
        return np.asarray(obs.state, dtype=np.float64), {}

    def step(self, action):
        if self._cursor is None:
            raise RuntimeError("step before reset, or after the episode ended")
        episode, t = self._cursor
        if isinstance(self.action_space, gymnasium.spaces.Discrete):
            action = int(action)
        else:
            action = [float(x) for x in np.asarray(action).ravel()]
        tr = self._step_q.call(StepRequest(episode=episode, t=t, action=action))
        self._cursor = None if tr.done else (episode, t + 1)
        info = {"t": tr.t}
        return (np.asarray(tr.next_state, dtype=np.float64), float(tr.reward), bool(tr.terminal),
                bool(tr.truncated), info)

    def close(self):
        if self._own:
            self.bus.close()


def spec_of(env: gymnasium.Env, names: Optional[list] = None,
            max_steps: Optional[int] = None) -> EnvSpec:
    """The ``EnvSpec`` of a Gymnasium environment with a ``Box`` observation space."""
    obs = env.observation_space
    if not isinstance(obs, gymnasium.spaces.Box) or len(obs.shape) != 1:
        raise ValueError("serve_env needs a one-dimensional Box observation space")
    n = obs.shape[0]
    names = names or [f"x{i}" for i in range(n)]
    variables = [VarSpec(name=names[i], low=float(obs.low[i]), high=float(obs.high[i]))
                 for i in range(n)]
    act = env.action_space
    if isinstance(act, gymnasium.spaces.Discrete):
        actions = EnvSpec.discrete([str(i) for i in range(int(act.n))])
    elif isinstance(act, gymnasium.spaces.Box):
        actions = EnvSpec.continuous([VarSpec(name=f"a{i}", low=float(act.low[i]),
                                              high=float(act.high[i]))
                                      for i in range(act.shape[0])])
    else:
        raise ValueError(f"serve_env cannot serve action space {act}")
    kind = env.spec.id if env.spec is not None else type(env.unwrapped).__name__
    if max_steps is None and env.spec is not None:
        max_steps = env.spec.max_episode_steps
    return EnvSpec(kind=kind, variables=variables, actions=actions, max_steps=max_steps)


class ServedEnv:
    """A Gymnasium environment served on the bus; ``close()`` withdraws it."""

    def __init__(self, env: gymnasium.Env, name: str, bus: Bus, spec: EnvSpec,
                 announce: bool):
        self.env, self.name, self.bus, self.spec = env, name, bus, spec
        self.steps = self.resets = self.refused = 0
        self._lock = threading.Lock()
        self._episode = -1
        self._cursor = None
        self._state = None
        bus.serve(f"sim/{name}/spec", None, lambda _b: spec, complete=True)
        bus.serve(f"sim/{name}/reset", Reset, self._reset, complete=True)
        bus.serve(f"sim/{name}/step", StepRequest, self._step, complete=True)
        self.presence = (bus.announce("sim", serves=[f"env {name}: gymnasium {spec.kind}"])
                         if announce else None)

    def _reset(self, body: Optional[Reset]) -> Observation:
        with self._lock:
            seed = body.seed if body is not None else None
            state, _ = self.env.reset(seed=None if seed is None else seed % 2**32)
            self._episode += 1
            self._cursor = (self._episode, 0)
            self._state = [float(x) for x in np.asarray(state).ravel()]
            self.resets += 1
            return Observation(episode=self._episode, state=self._state)

    def _step(self, body: Optional[StepRequest]) -> Transition:
        with self._lock:
            if body is None:
                self.refused += 1
                raise ValueError("step needs a StepRequest body")
            if self._cursor is None:
                self.refused += 1
                raise ValueError("the environment has not been reset")
            if (body.episode, body.t) != self._cursor:
                self.refused += 1
                raise ValueError(
                    f"out of sync: request is for episode {body.episode} step {body.t}, the "
                    f"simulator is at episode {self._cursor[0]} step {self._cursor[1]} "
                    "(is another client driving this environment?)")
            if not self.env.action_space.contains(
                    body.action if isinstance(body.action, int) else np.asarray(body.action)):
                self.refused += 1
                raise ValueError(f"invalid action: {body.action!r} is not in {self.env.action_space}")
            state, reward, terminal, truncated, _ = self.env.step(body.action)
            next_state = [float(x) for x in np.asarray(state).ravel()]
            tr = Transition(episode=self._cursor[0], t=self._cursor[1], state=self._state,
                            action=body.action, reward=float(reward), next_state=next_state,
                            terminal=bool(terminal), truncated=bool(truncated))
            self._state = next_state
            self._cursor = None if tr.done else (self._cursor[0], self._cursor[1] + 1)
            self.steps += 1
            self.bus.put(f"sim/{self.name}/transitions", tr)
            return tr

    def close(self) -> None:
        if self.presence is not None:
            self.presence.withdraw()


def serve_env(env: gymnasium.Env, name: str, bus: Optional[Bus] = None,
              names: Optional[list] = None, max_steps: Optional[int] = None,
              announce: bool = True) -> ServedEnv:
    """Serves ``env`` on the bus as ``name`` (its variables named ``names``, default ``x0…``)
    until the returned ``ServedEnv`` is closed or the process ends."""
    bus = bus or Bus()
    return ServedEnv(env, name, bus, spec_of(env, names, max_steps), announce)


class RemoteVectorEnv(gymnasium.vector.VectorEnv):
    """The slots of a simulator serving ``--envs N`` as a Gymnasium vector environment: every
    ``step`` is one request on ``sim/{name}/batch`` for all N.

    Autoreset is Gymnasium's next-step mode: a slot whose episode ended on one ``step`` is
    reset on the next (its action ignored; reward 0, not terminated, not truncated).
    ``reset(seed=s)`` seeds slot k with ``s + k`` (a list gives one seed per slot).
    """

    metadata = {"render_modes": [], "autoreset_mode": gymnasium.vector.AutoresetMode.NEXT_STEP}

    def __init__(self, name: str, bus: Optional[Bus] = None, wait: float = 10.0,
                 timeout: float = 5.0):
        self._own = bus is None
        self.bus = bus or Bus()
        self.name = name
        self.env_spec: EnvSpec = self.bus.get_waiting(f"sim/{name}/spec", EnvSpec, wait=wait,
                                                      timeout=timeout)
        self.num_envs = self.env_spec.envs
        self.single_observation_space, self.single_action_space = spaces(self.env_spec)
        self.observation_space = gymnasium.vector.utils.batch_space(
            self.single_observation_space, self.num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space,
                                                               self.num_envs)
        self._discrete = "Discrete" in self.env_spec.actions
        self._batch = self.bus.querier(f"sim/{name}/batch", BatchReply, timeout)
        self._cursors: list = [None] * self.num_envs
        self._obs = np.zeros((self.num_envs, len(self.env_spec.variables)), dtype=np.float64)

    def reset(self, *, seed=None, options: Optional[dict] = None):
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, int):
            seeds = [seed + k for k in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"{len(seeds)} seeds for {n} environments")
        self._exchange(BatchRequest(resets=[{"slot": k, "seed": s} for k, s in enumerate(seeds)]))
        return self._obs.copy(), {}

    def step(self, actions):
        actions = np.asarray(actions)
        n = self.num_envs
        resets, slots, episodes, ts, rows = [], [], [], [], []
        for k, cursor in enumerate(self._cursors):
            if cursor is None:
                resets.append({"slot": k, "seed": None})
            else:
                slots.append(k)
                episodes.append(cursor[0])
                ts.append(cursor[1])
                rows.append(actions[k])
        if self._discrete:
            column = {"Discrete": [int(a) for a in rows]}
        else:
            dims = len(self.env_spec.actions["Continuous"]["dims"])
            column = {"Continuous": {"dims": dims,
                                     "values": [float(x) for r in rows for x in np.ravel(r)]}}
        request = BatchRequest(resets=resets, steps={"slots": slots, "episodes": episodes,
                                                     "ts": ts, "actions": column})
        reply = self._exchange(request)
        rewards = np.zeros(n, dtype=np.float64)
        terminated = np.zeros(n, dtype=np.bool_)
        truncated = np.zeros(n, dtype=np.bool_)
        steps = reply.steps
        for i, k in enumerate(steps["slots"]):
            rewards[k] = steps["rewards"][i]
            terminated[k] = steps["terminal"][i]
            truncated[k] = steps["truncated"][i]
        return self._obs.copy(), rewards, terminated, truncated, {}

    def _exchange(self, request: BatchRequest) -> BatchReply:
        reply = self._batch.call(request)
        if reply.refused:
            r = reply.refused[0]
            self._cursors[r["slot"]] = None
            raise RemoteError(self._batch.key, f"slot {r['slot']}: {r['reason']}")
        for o in reply.observations:
            k, obs = o["slot"], o["observation"]
            self._cursors[k] = (obs["episode"], 0)
            self._obs[k] = obs["state"]
        steps = reply.steps
        if steps.get("slots"):
            d = steps["dims"]
            nxt = np.asarray(steps["next_states"], dtype=np.float64).reshape(-1, d)
            for i, k in enumerate(steps["slots"]):
                done = steps["terminal"][i] or steps["truncated"][i]
                self._cursors[k] = None if done else (steps["episodes"][i], steps["ts"][i] + 1)
                self._obs[k] = nxt[i]
        return reply

    def close(self, **kwargs):
        if self._own:
            self.bus.close()
