#!/usr/bin/env python3
"""A learner written in Python, plugged into skillbus: it learns a skill on a remote simulator
and announces it on `skills/{id}`, where the Rust library stores it like any other.

    python skill_agent.py --env mountaincar [--episodes 20] [--namespace NS]

It announces itself (`skillbus ps` lists it, with what it serves), drives the environment
through `skillbus.gym.RemoteEnv`, learns with linear Sarsa(λ) over the same full Fourier basis
the Rust learners use (coefficients c ∈ {0..n}^m, the last variable fastest, state scaled to
[0, 1] by the spec's bounds, features cos(π c·u)), and publishes one `SkillDef` per
`--announce-every` episodes and at the end: its policy (the weights), a `Goal` termination, an
initiation set that is the whole state space (kind `Always`), and its provenance. Prints one line
per episode: episode, return, steps (and publishes it as an `EpisodeStat` on
`metrics/{agent}/episodes`, so `skillbus dash` draws its curve).
"""

import argparse
import itertools

import numpy as np

import skillbus
from skillbus.gym import RemoteEnv


class Fourier:
    """The full Fourier basis of order `order` over the bounds `low`..`high`."""

    def __init__(self, order, low, high):
        self.c = np.array(list(itertools.product(range(order + 1), repeat=len(low))), dtype=float)
        self.low, self.span = np.asarray(low, float), np.asarray(high, float) - np.asarray(low, float)

    def __call__(self, s):
        u = np.clip((np.asarray(s, float) - self.low) / self.span, 0.0, 1.0)
        return np.cos(np.pi * self.c @ u)


def skill(env_name, spec, order, weights, episodes, agent):
    bounds = [[v.low, v.high] for v in spec.variables]
    n = len(spec.variables)
    return skillbus.SkillDef(
        id=f"{agent}-{env_name}-goal", name=f"reach the goal of {env_name} (Python Sarsa)",
        version=episodes, env=env_name,
        abstraction={"name": "full", "features": [{"Var": i} for i in range(n)],
                     "bounds": bounds, "actions": None,
                     "fourier": {"order": order, "kind": "Full"}},
        policy={"fourier": {"order": order, "kind": "Full"}, "weights": weights.tolist()},
        initiation={"kind": "Always", "degree": 0, "bounds": bounds, "weights": [],
                    "max_distance": None, "positives": []},
        termination="Goal", parent=None, tags=["python", "sarsa"],
        provenance={"agent": agent, "trajectories": [],
                    "note": f"linear Sarsa(lambda) over a Fourier basis of order {order}, "
                            f"{episodes} episodes"},
        created_ms=0)


def learn(bus, env_name, episodes, order=3, alpha=0.01, lam=0.9, max_steps=2000,
          announce_every=10, agent="python", seed=0, log=print):
    env = RemoteEnv(env_name, bus=bus)
    spec = env.env_spec
    basis = Fourier(order, [v.low for v in spec.variables], [v.high for v in spec.variables])
    actions = env.action_space.n
    w = np.zeros((actions, len(basis.c)))
    alpha = alpha / np.maximum(1.0, np.linalg.norm(basis.c, axis=1))  # per-feature step sizes
    rng = np.random.default_rng(seed)
    returns = []
    for episode in range(1, episodes + 1):
        s, _ = env.reset(seed=seed + episode)
        phi = basis(s)
        q = w @ phi
        a = int(rng.choice(np.flatnonzero(q == q.max())))
        z = np.zeros_like(w)
        ret, steps = 0.0, 0
        while True:
            s2, r, terminal, truncated, _ = env.step(a)
            ret += r
            steps += 1
            delta = r - q[a]
            z *= lam
            z[a] += phi
            if terminal:
                w += alpha * delta * z
                break
            phi = basis(s2)
            q = w @ phi
            a2 = int(rng.choice(np.flatnonzero(q == q.max())))
            delta += q[a2]
            w += alpha * delta * z
            q = w @ phi
            a = a2
            if truncated or steps >= max_steps:
                break
        returns.append(ret)
        log(f"{episode:>7}  {ret:>10.1f}  {steps:>5}")
        bus.put(f"metrics/{agent}/episodes",
                skillbus.EpisodeStat(agent=agent, run=0, episode=episode, ret=ret, steps=steps))
        if episode % announce_every == 0 or episode == episodes:
            d = skill(env_name, spec, order, w, episode, agent)
            bus.put(f"skills/{d.id}", d)
    return returns, w


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--env", default="mountaincar")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--namespace", default="default")
    ap.add_argument("--agent", default="python")
    args = ap.parse_args()
    with skillbus.Bus(args.namespace) as bus:
        presence = bus.announce("agent", instance=args.agent,
                                serves=[f"skills/{args.agent}-{args.env}-goal"])
        print("episode  return      steps", flush=True)
        learn(bus, args.env, args.episodes, agent=args.agent,
              log=lambda line: print(line, flush=True))
        # Announced again after a moment, so a store that joined late has it too.
        presence.withdraw()


if __name__ == "__main__":
    main()
