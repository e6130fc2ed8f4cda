"""The Rust Pinball serving `--envs N` as a Gymnasium vector environment: the same
observations, rewards and ends as N single simulators with the same seeds, next-step autoreset,
refusals as typed errors, and the steps per second of one request for all N."""

import time

import numpy as np
import pytest

import skillbus
from skillbus.gym import RemoteEnv, RemoteVectorEnv


def test_slots_step_as_single_simulators_do(spawn, namespace):
    vec = spawn("sim", "pinball", "--name", "vec", "--envs", "4", "--max-steps", "500")
    singles = [spawn("sim", "pinball", "--name", f"one{k}", "--max-steps", "500")
               for k in range(4)]
    for p in [vec, *singles]:
        p.wait_for("serving")
    bus = skillbus.Bus(namespace)
    try:
        env = RemoteVectorEnv("vec", bus=bus)
        assert env.num_envs == 4 and env.observation_space.shape == (4, 4)
        ones = [RemoteEnv(f"one{k}", bus=bus) for k in range(4)]
        obs, _ = env.reset(seed=20)
        expect = np.stack([one.reset(seed=20 + k)[0] for k, one in enumerate(ones)])
        assert np.array_equal(obs, expect)
        rng = np.random.default_rng(5)
        for _ in range(40):
            actions = rng.integers(0, 5, size=4)
            obs, rewards, term, trunc, _ = env.step(actions)
            for k, one in enumerate(ones):
                o, r, te, tr, _ = one.step(int(actions[k]))
                assert np.array_equal(obs[k], o) and rewards[k] == r
                assert (term[k], trunc[k]) == (te, tr)
    finally:
        bus.close()


def test_next_step_autoreset_and_refusals(spawn, namespace):
    sim = spawn("sim", "pinball", "--name", "vec", "--envs", "3", "--max-steps", "5")
    sim.wait_for("serving")
    bus = skillbus.Bus(namespace)
    try:
        env = RemoteVectorEnv("vec", bus=bus)
        env.reset(seed=1)
        for _ in range(4):
            _, _, term, trunc, _ = env.step([0, 1, 2])
            assert not trunc.any()
        _, _, _, trunc, _ = env.step([0, 1, 2])
        assert trunc.all(), "the fifth step reaches the cap"
        obs, rewards, term, trunc, _ = env.step([0, 1, 2])
        assert (rewards == 0).all() and not term.any() and not trunc.any()
        assert env.single_observation_space.contains(obs[0])
        _, rewards, _, _, _ = env.step([0, 1, 2])
        assert (rewards != 0).all(), "after the autoreset the slots step again"
        # A slot out of step is refused with the simulator's reason.
        with pytest.raises(skillbus.RemoteError) as e:
            bus.get("sim/vec/batch", skillbus.BatchReply, skillbus.BatchRequest(
                resets=[{"slot": 7, "seed": None}]))
        assert "slot 7 out of range" in e.value.reason
        env._cursors[1] = (env._cursors[1][0], 99)
        with pytest.raises(skillbus.RemoteError) as e:
            env.step([0, 1, 2])
        assert "slot 1" in e.value.reason and "out of sync" in e.value.reason
    finally:
        bus.close()


def test_steps_per_second_of_a_vector(spawn, namespace):
    n = 64
    sim = spawn("sim", "pinball", "--name", "vec", "--envs", str(n))
    sim.wait_for("serving")
    bus = skillbus.Bus(namespace)
    try:
        env = RemoteVectorEnv("vec", bus=bus)
        env.reset(seed=0)
        actions = np.zeros(n, dtype=np.int64)
        calls = 200
        start = time.perf_counter()
        for i in range(calls):
            actions[:] = i % 5
            env.step(actions)
        rate = calls * n / (time.perf_counter() - start)
        print(f"\nRemoteVectorEnv from Python, {n} Pinball slots: {rate:.0f} env steps/s")
        assert rate > 0
    finally:
        bus.close()
