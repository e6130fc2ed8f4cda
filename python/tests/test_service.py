"""A learner in Python plugged in beside Rust processes: `examples/python/skill_agent.py`
learns on MountainCar (served from Python) and announces its skill; `skillbus ps` (Rust) lists
it with what it serves, the Rust library store keeps its skill and finds it applicable (the
Rust side evaluates the Python-made skill), and the Python clients — presence, the library, a
subscription to the episode statistics — see all of it."""

import json
import subprocess
import sys
import time
from pathlib import Path

import gymnasium
import numpy as np

import skillbus
from skillbus.gym import serve_env
from skillbus.library import Library

ROOT = Path(__file__).resolve().parents[2]


def run(args):
    return subprocess.run([str(a) for a in args], capture_output=True, text=True, timeout=60)


def test_a_python_learner_announces_a_skill_the_rust_library_uses(spawn, namespace, tmp_path,
                                                                  skillbus_bin):
    store = spawn("library", "serve", "--db", str(tmp_path / "lib.db"), "--sync-interval", "0")
    store.wait_for("library serving")
    bus = skillbus.Bus(namespace)
    served = serve_env(gymnasium.make("MountainCar-v0", max_episode_steps=1500), "mountaincar",
                       bus=bus, names=["position", "velocity"])
    stats = []
    bus.subscribe("metrics/*/episodes", skillbus.EpisodeStat, lambda k, s: stats.append(s))
    episodes = 20
    agent = subprocess.Popen([sys.executable, str(ROOT / "examples/python/skill_agent.py"),
                              "--namespace", namespace, "--env", "mountaincar",
                              "--episodes", str(episodes)],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # While it learns, the Rust `ps` lists it and the Python env with what they serve.
    listed = None
    for _ in range(100):
        ps = run([skillbus_bin, "--namespace", namespace, "ps", "--json"])
        rows = [json.loads(line) for line in ps.stdout.splitlines() if line.strip()]
        if any(r["role"] == "agent" and r["instance"] == "python" for r in rows):
            listed = rows
            break
        time.sleep(0.2)
    assert listed, ps.stdout + ps.stderr
    agent_row = next(r for r in listed if r["instance"] == "python")
    assert agent_row["serves"] == ["skills/python-mountaincar-goal"]
    assert any(r["role"] == "sim" and "gymnasium MountainCar-v0" in r["serves"][0] for r in listed)
    # And so does Python's presence listing.
    assert any(role == "library" and info is not None for role, _, info in bus.processes())

    out, _ = agent.communicate(timeout=600)
    assert agent.returncode == 0, out
    returns = [float(line.split()[1]) for line in out.splitlines() if line.split()[0].isdigit()]
    assert len(returns) == episodes
    print(f"Python Sarsa on MountainCar: mean return of the first 5 episodes "
          f"{np.mean(returns[:5]):.1f}, of the last 5 {np.mean(returns[-5:]):.1f}")
    assert np.mean(returns[-5:]) > np.mean(returns[:5])
    for _ in range(50):
        if len(stats) >= episodes:
            break
        time.sleep(0.1)
    assert [s.episode for s in stats] == list(range(1, episodes + 1))

    # The Rust store kept the Python skill, and finds it applicable at a state.
    ls = run([skillbus_bin, "--namespace", namespace, "skills", "ls", "--env", "mountaincar",
              "--json"])
    ids = [json.loads(line)["id"] for line in ls.stdout.splitlines() if line.strip()]
    assert "python-mountaincar-goal" in ids, ls.stdout + ls.stderr
    app = run([skillbus_bin, "--namespace", namespace, "skills", "applicable", "--env",
               "mountaincar", "--state=-0.5,0", "--json"])
    assert "python-mountaincar-goal" in app.stdout, app.stdout + app.stderr
    # The same through the Python library client.
    lib = Library(bus)
    skills = {s.id: s for s in lib.skills("mountaincar")}
    assert skills["python-mountaincar-goal"].version == episodes
    assert skills["python-mountaincar-goal"].provenance["agent"] == "python"
    assert [d.id for d, _ in lib.applicable("mountaincar", [-0.5, 0.0])] == ["python-mountaincar-goal"]
    served.close()
    bus.close()
