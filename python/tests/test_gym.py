import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from skyguide.gym import FormationEnv, VectorFormationEnv, slot_tracking_action


def rollout(env, seed, steps, policy):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(policy(obs))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_the_environment_passes_gymnasiums_checker():
    env = FormationEnv("narrow_gap", max_episode_steps=200)
    check_env(env, skip_render_check=True)
    assert env.action_space.shape == (10,)
    assert env.observation_space.shape == (5 * 8 + 6,)


def test_reset_with_a_seed_replays_the_episode_bit_for_bit():
    env = FormationEnv("narrow_gap", max_episode_steps=300)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.3, 0.3, size=(300, 10))
    it = iter(actions)
    a_obs, a_rew = rollout(env, 11, 300, lambda o: next(it))
    it = iter(actions)
    b_obs, b_rew = rollout(env, 11, 300, lambda o: next(it))
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    c_obs, _ = rollout(env, 12, 1, lambda o: actions[0])
    assert not np.array_equal(a_obs[0], c_obs[0])  # another seed, another start


def test_slot_tracking_through_the_environment_reaches_the_goal():
    env = FormationEnv("narrow_gap")
    obs, _ = env.reset(seed=1)
    total, errors = 0.0, []
    while True:
        obs, r, term, trunc, info = env.step(slot_tracking_action(obs, env.followers, env.u_max))
        total += r
        errors.append(info["slot_error"])
        if term or trunc:
            break
    assert term and not trunc and info["stop"] == "goal reached"
    assert info["result"]["reached_goal"] and info["result"]["collisions"] == 0
    assert np.mean(errors[len(errors) // 2:]) < 0.5


def test_a_collision_terminates_with_its_penalty():
    env = FormationEnv("narrow_gap", reward_weights={"collision": 50.0})
    obs, _ = env.reset(seed=1)
    # every follower flies to the formation centre: they meet
    for _ in range(3000):
        per = obs[:40].reshape(5, 8)
        obs, r, term, trunc, info = env.step(np.clip(-per[:, 0:2].reshape(-1), -1, 1))
        if term or trunc:
            break
    assert term and "hit" in info["stop"] and r < -40.0


def test_the_vector_environment_is_the_single_one_in_parallel():
    venv = VectorFormationEnv("narrow_gap", num_envs=3, max_episode_steps=40, threads=2)
    env = FormationEnv("narrow_gap", max_episode_steps=40)
    obs, info = venv.reset(seed=[5, 6, 7])
    singles = [env.reset(seed=s)[0] for s in (5, 6, 7)]
    assert np.array_equal(obs, np.array(singles))
    rng = np.random.default_rng(1)
    acts = rng.uniform(-0.2, 0.2, size=(40, 3, 10))
    rows = []
    for a in acts:
        o, r, term, trunc, info = venv.step(a)
        rows.append((o, r))
    assert trunc.all() and not term.any()  # the 40-step limit, all at once
    env.reset(seed=6)
    for k, a in enumerate(acts):
        o, r, *_ = env.step(a[1])
        assert np.array_equal(o, rows[k][0][1]) and r == rows[k][1][1]
    # next-step autoreset: the step after the end starts new episodes, reward 0
    o, r, term, trunc, info = venv.step(acts[0])
    assert (r == 0).all() and not term.any() and not trunc.any()
    assert (o[:, -1] < 1e-2).all()  # elapsed share of T_r: a fresh start


def test_pettingzoo_parallel_api():
    from pettingzoo.test import parallel_api_test

    from skyguide.pz import FormationParallelEnv

    env = FormationParallelEnv("narrow_gap", max_episode_steps=50)
    parallel_api_test(env, num_cycles=60)
    obs, _ = env.reset(seed=3)
    assert sorted(obs) == [f"uav_{i}" for i in range(1, 6)] and obs["uav_1"].shape == (14,)
