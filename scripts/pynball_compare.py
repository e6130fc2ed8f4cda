"""Steps per second of pynball-rl on a skillbus Pinball configuration and action sequence.

Used by scripts/pynball_compare.sh. Converts the `.cfg` table to pynball-rl's TOML format,
writes the seeded random action sequence (one digit 0-4 per action) for the Rust side to
replay, then steps pynball-rl through the same sequence and prints `steps_per_second=...`.

pynball-rl's physics differ in details from the reference (ball-radius goal test, a different
edge test, an exception instead of the bounds check), so its trajectory is not the same one;
only the work per step is comparable.
"""

import argparse
import random
import time
from pathlib import Path

from pynball_rl import PynBall


def read_cfg(path):
    cfg = {"polygons": []}
    for line in Path(path).read_text().splitlines():
        tok = line.split()
        if not tok:
            continue
        nums = [float(t) for t in tok[1:]]
        if tok[0] == "ball":
            cfg["radius"] = nums[0]
        elif tok[0] == "target":
            cfg["target"] = nums
        elif tok[0] == "start":
            cfg["starts"] = [nums[i:i + 2] for i in range(0, len(nums), 2)]
        elif tok[0] == "polygon":
            cfg["polygons"].append([nums[i:i + 2] for i in range(0, len(nums), 2)])
    return cfg


def write_toml(cfg, path, seed):
    def pts(ps):
        return "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in ps) + "]"

    out = [
        f"seed = {seed}",
        "step_duration = 20",
        "drag = 0.995",
        "stddev_x = 0.0",
        "stddev_y = 0.0",
        "allow_noop = true",
        "[ball]",
        f"starts = {pts(cfg['starts'])}",
        f"radius = {cfg['radius']!r}",
        "[target]",
        f"location = [{cfg['target'][0]!r}, {cfg['target'][1]!r}]",
        f"radius = {cfg['target'][2]!r}",
    ]
    for poly in cfg["polygons"]:
        out += ["[[obstacles]]", f"points = {pts(poly)}"]
    Path(path).write_text("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True, help="skillbus .cfg file")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-steps", type=int, default=1000)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()

    work = Path(a.workdir)
    work.mkdir(parents=True, exist_ok=True)
    toml = work / "pynball.toml"
    write_toml(read_cfg(a.config), toml, a.seed)
    rng = random.Random(a.seed)
    actions = [rng.randrange(5) for _ in range(a.steps)]
    (work / "actions.txt").write_text("".join(map(str, actions)) + "\n")

    env = PynBall(toml)
    env.reset()
    episodes, goals, out_of_bounds, t = 1, 0, 0, 0
    start = time.perf_counter()
    for act in actions:
        try:
            _, _, terminal, _ = env.step(act)
        except RuntimeError:  # pynball-rl raises when the ball leaves the square
            terminal = True
            out_of_bounds += 1
        t += 1
        if terminal or t >= a.max_steps:
            goals += int(terminal)
            episodes += 1
            t = 0
            env.reset()
    secs = time.perf_counter() - start
    print(f"pynball-rl steps={a.steps} episodes={episodes} goals={goals} out_of_bounds={out_of_bounds} seconds={secs:.3f}")
    print(f"steps_per_second={a.steps / secs:.0f}")


if __name__ == "__main__":
    main()
