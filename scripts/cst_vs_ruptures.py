#!/usr/bin/env python3
"""Side by side, in one run on the same data: the CST segmenter (agents/cst, online MAP
changepoints, a line in t as the model) and ruptures' Pelt with the "linear" cost, on a
piecewise-linear signal y = a_i + b_i t + N(0, sigma^2) with 3 changepoints.

Called by scripts/cst_vs_ruptures.sh, which builds the Rust example and passes its path."""

import argparse
import math
import subprocess
import time

import numpy as np
import ruptures as rpt


def signal(n, k, sigma, seed):
    """n points, k changepoints at least n/(2(k+1)) apart, jumps of at least 10 sigma."""
    rng = np.random.default_rng(seed)
    gap = n // (2 * (k + 1))
    while True:
        cps = np.sort(rng.choice(np.arange(gap, n - gap), size=k, replace=False))
        if np.all(np.diff(np.concatenate(([0], cps, [n]))) >= gap):
            break
    bounds = np.concatenate(([0], cps, [n]))
    t = np.arange(n, dtype=float)
    y = np.empty(n)
    prev = None
    for s in range(k + 1):
        t0 = bounds[s]
        while True:
            a, b = rng.uniform(-50, 50), rng.uniform(-0.05, 0.05)
            if prev is None or abs(a + b * t0 - prev[0] - prev[1] * t0) >= 10 * sigma:
                break
        prev = (a, b)
        seg = slice(bounds[s], bounds[s + 1])
        y[seg] = a + b * t[seg]
    y += sigma * rng.standard_normal(n)
    return t, y, [int(c) for c in cps]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cst", required=True, help="path of the cst_segment_signal example")
    p.add_argument("--data", required=True, help="where to write the t,y data")
    p.add_argument("--points", type=int, default=2000)
    p.add_argument("--changepoints", type=int, default=3)
    p.add_argument("--sigma", type=float, default=1.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jump", type=int, default=1, help="ruptures' jump (1 = every point)")
    p.add_argument("--repeat", type=int, default=20, help="CST runs (best time kept)")
    a = p.parse_args()

    t, y, truth = signal(a.points, a.changepoints, a.sigma, a.seed)
    np.savetxt(a.data, np.column_stack([t, y]), delimiter=",", fmt="%.17g")
    print(f"signal: {a.points} points, true changepoints {truth}, sigma {a.sigma}, seed {a.seed}")

    # ruptures: CostLinear regresses column 0 on the others: [y, 1, t].
    design = np.column_stack([y, np.ones_like(t), t])
    pen = 3 * math.log(a.points) * a.sigma**2  # BIC-like: 3 parameters per segment
    start = time.perf_counter()
    bkps = rpt.Pelt(model="linear", min_size=3, jump=a.jump).fit(design).predict(pen=pen)
    py_s = time.perf_counter() - start
    py_cps = [int(b) for b in bkps[:-1]]
    print(f"ruptures Pelt(linear, min_size=3, jump={a.jump}, pen={pen:.2f}): {py_cps} in {py_s:.3f} s")

    wall = time.perf_counter()
    out = subprocess.run(
        [a.cst, a.data, "--repeat", str(a.repeat), "--expected-length", str(a.points / (a.changepoints + 1)),
         "--noise-var", str(a.sigma**2)],
        check=True, capture_output=True, text=True,
    ).stdout
    wall = time.perf_counter() - wall
    kv = dict(line.split("=", 1) for line in out.split())
    rs_cps = [int(c) for c in kv["changepoints"].split(",") if c]
    rs_s = float(kv["seconds"])
    print(f"CST (N=100, M=50, k={a.points / (a.changepoints + 1):.0f}): {rs_cps} in {rs_s * 1e3:.3f} ms "
          f"(best of {a.repeat} runs; the whole process, reading the file and all {a.repeat} runs: {wall * 1e3:.1f} ms)")

    def within(found, tol):
        return len(found) == len(truth) and all(abs(f - c) <= tol for f, c in zip(found, truth))

    print(f"same changepoints as ruptures: {rs_cps == py_cps}; both within 3 steps of the truth: "
          f"ruptures {within(py_cps, 3)}, CST {within(rs_cps, 3)}")
    print(f"speed ratio: {py_s / rs_s:.0f}x (goal: >= 50x)")


if __name__ == "__main__":
    main()
