"""Steps per second of `skillbus.gym.RemoteEnv` against a skillbus simulator on the bus.

    python remote_env.py --env pinball [--steps 20000] [--namespace NS] [--seed 1]

Random actions (seeded), a reset whenever an episode ends; prints `steps_per_second=...` and
the step round trip's median in microseconds. Used by scripts/python_remote_env.sh.
"""

import argparse
import statistics
import time

import numpy as np

import skillbus
from skillbus.gym import RemoteEnv


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--env", default="pinball")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--namespace", default="default")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    with skillbus.Bus(args.namespace) as bus:
        env = RemoteEnv(args.env, bus=bus)
        rng = np.random.default_rng(args.seed)
        env.reset(seed=args.seed)
        for _ in range(200):  # warm up
            if env.step(int(rng.integers(env.action_space.n)))[2]:
                env.reset()
        env.reset(seed=args.seed)
        times = []
        start = time.perf_counter()
        for _ in range(args.steps):
            t0 = time.perf_counter()
            _, _, terminal, truncated, _ = env.step(int(rng.integers(env.action_space.n)))
            times.append(time.perf_counter() - t0)
            if terminal or truncated:
                env.reset()
        elapsed = time.perf_counter() - start
    print(f"steps_per_second={args.steps / elapsed:.0f}")
    print(f"step_p50_us={statistics.median(times) * 1e6:.0f}")


if __name__ == "__main__":
    main()
