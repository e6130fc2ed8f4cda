"""Gymnasium both ways, against real Rust processes: the Rust Pinball as a `gymnasium.Env`
(passing Gymnasium's own checker), the errors a Python client gets, and Gymnasium's
MountainCar served from Python to the Rust skill-chaining agent, whose skills reach the
library."""

import json
import subprocess
import time

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import skillbus
from skillbus.gym import RemoteEnv, serve_env


@pytest.fixture
def pinball(spawn, namespace):
    sim = spawn("sim", "pinball", "--name", "pinball", "--max-steps", "500")
    sim.wait_for("serving")
    bus = skillbus.Bus(namespace)
    yield bus
    bus.close()


def test_the_rust_pinball_passes_gymnasiums_checker(pinball):
    env = RemoteEnv("pinball", bus=pinball)
    assert env.observation_space.shape == (4,)
    assert env.action_space == gymnasium.spaces.Discrete(5)
    check_env(env, skip_render_check=True)
    # Seeded resets are reproducible, through the bus.
    a, _ = env.reset(seed=7)
    b, _ = env.reset(seed=7)
    assert np.array_equal(a, b)
    obs, reward, terminal, truncated, info = env.step(0)
    assert obs.shape == (4,) and isinstance(reward, float)


def test_errors_are_typed_and_say_what_rust_says(pinball, namespace):
    env = RemoteEnv("pinball", bus=pinball)
    env.reset(seed=1)
    # Out of turn: the simulator's own refusal, as a Rust client gets it.
    with pytest.raises(skillbus.RemoteError) as e:
        pinball.get("sim/pinball/step", skillbus.Transition,
                    skillbus.StepRequest(episode=99, t=5, action=0))
    assert "out of sync" in e.value.reason and "episode 99 step 5" in e.value.reason
    # A malformed request: refused with the decoding error, and the simulator goes on.
    replies = pinball.session.get(pinball.key("sim/pinball/step"), payload=b"\xff\x00garbage",
                                  encoding="application/cbor;skillbus.StepRequest/v1",
                                  timeout=5.0)
    errors = [r.err.payload.to_string() for r in replies if r.err is not None]
    assert errors and errors[0].startswith("invalid request:"), errors
    env.step(1)
    # Nothing serves this env: NoResponder (or Timeout), never a hang.
    with pytest.raises((skillbus.NoResponder, skillbus.Timeout)):
        pinball.get("sim/nothing-here/spec", skillbus.EnvSpec, timeout=1.0)
    with pytest.raises((skillbus.NoResponder, skillbus.Timeout)):
        RemoteEnv("nothing-here", bus=pinball, wait=1.0, timeout=0.5)


class Named(gymnasium.Wrapper):
    """MountainCar without Gymnasium's 200-step limit (the agent's own cap applies)."""


def test_the_chaining_agent_learns_mountain_car_served_from_python(spawn, namespace, tmp_path):
    store = spawn("library", "serve", "--db", str(tmp_path / "lib.db"), "--sync-interval", "0")
    store.wait_for("library serving")
    bus = skillbus.Bus(namespace)
    car = gymnasium.make("MountainCar-v0", max_episode_steps=2000)
    served = serve_env(car, "mountaincar", bus=bus, names=["position", "velocity"])
    episodes = 60
    agent = spawn("agent", "chaining", "--env", "mountaincar", "--episodes", str(episodes),
                  "--max-steps", "2000", "--task-alpha", "0.01", "--option-alpha", "0.01",
                  "--announce-every", "10", "--seed", "3")
    assert agent.wait(timeout=900) == 0, "\n".join(agent.seen)
    rows = [line.split() for line in agent.seen if line.split() and line.split()[0].isdigit()]
    returns = [float(r[1]) for r in rows]
    assert len(returns) == episodes, "\n".join(agent.seen)
    first, last = np.mean(returns[:10]), np.mean(returns[-10:])
    print(f"MountainCar from Python: mean return of the first 10 episodes {first:.1f}, "
          f"of the last 10 {last:.1f}; {served.steps} steps served")
    assert last > first + 100, (first, last)
    # The skills it announced reached the library.
    ls = None
    for _ in range(50):
        ls = subprocess.run([agent.args[0], "--namespace", namespace, "skills", "ls", "--env",
                             "mountaincar", "--json"], capture_output=True, text=True)
        if ls.returncode == 0 and ls.stdout.strip():
            break
        time.sleep(0.2)
    skills = [json.loads(line) for line in ls.stdout.splitlines() if line.strip()]
    print("skills stored:", [s.get("id") for s in skills])
    assert skills, ls.stdout + ls.stderr
    served.close()
    bus.close()
