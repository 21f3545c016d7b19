"""Learn a formation law through skyguide's Gymnasium environment with numpy alone.

The policy: each follower flies  u_i = a · v_i* + b · (p_i* − p_i) + c · (v_i* − v_i),
its slot's velocity v_i* (feed-forward), a pull towards its slot p_i* and a damping of
its velocity error; three numbers (a, b, c). A cross-entropy search improves them from
a poor start (a = 0.2, b = 0.2, c = 0) on episodes of narrow_gap.ron, scoring each by
the mean slot error of its followers. It prints that score and the GMAE of the whole
mission (``skyguide world``'s gmae_x/gmae_y, from the episode's result) before and after.

    python examples/cem_slot_gains.py --iterations 5 --population 10 --steps 800
"""

import argparse

import numpy as np

from skyguide.gym import FormationEnv


def act(theta, obs, n, u_max):
    per = obs[: 8 * n].reshape(n, 8)
    pos, vel, slot, slot_vel = per[:, 0:2], per[:, 2:4], per[:, 4:6], per[:, 6:8]
    u = theta[0] * slot_vel + theta[1] * (slot - pos) + theta[2] * (slot_vel - vel)
    return np.clip(u.reshape(-1) / u_max, -1.0, 1.0)


def episode_error(env, theta, seed):
    """Mean slot error (m) over the episode; a failed episode scores its error plus 10 m."""
    obs, _ = env.reset(seed=seed)
    errors = []
    while True:
        obs, _, term, trunc, info = env.step(act(theta, obs, env.followers, env.u_max))
        errors.append(info["slot_error"])
        if term or trunc:
            break
    failed = term and info.get("stop") != "goal reached"
    return float(np.mean(errors)) + (10.0 if failed else 0.0)


def score(env, theta, seeds):
    return float(np.mean([episode_error(env, theta, s) for s in seeds]))


def mission_gmae(world, theta, seed):
    """Fly a whole mission with the policy; its GMAE (x, y) as ``skyguide world`` reports it."""
    env = FormationEnv(world)
    obs, _ = env.reset(seed=seed)
    while True:
        obs, _, term, trunc, info = env.step(act(theta, obs, env.followers, env.u_max))
        if term or trunc:
            r = info["result"]
            return r["gmae_x"], r["gmae_y"], r["reached_goal"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", default="narrow_gap.ron")
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--elite", type=int, default=3)
    ap.add_argument("--steps", type=int, default=800, help="control steps per episode")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    env = FormationEnv(args.world, max_episode_steps=args.steps)
    rng = np.random.default_rng(args.seed)
    seeds = [1, 2]
    mean, std = np.array([0.2, 0.2, 0.0]), np.array([0.5, 0.5, 0.3])
    before = score(env, mean, seeds)
    gx, gy, ok = mission_gmae(args.world, mean, 1)
    print(f"before: theta = {np.round(mean, 3).tolist()}, mean slot error {before:.3f} m; "
          f"mission GMAE {gx:.3f}/{gy:.3f} m (goal reached: {ok})")
    for it in range(args.iterations):
        pop = mean + std * rng.standard_normal((args.population, 3))
        scores = np.array([score(env, th, seeds) for th in pop])
        elite = pop[np.argsort(scores)[: args.elite]]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.02
        print(f"iteration {it + 1}: best {scores.min():.3f} m, mean theta {np.round(mean, 3).tolist()}")
    after = score(env, mean, seeds)
    hx, hy, ok = mission_gmae(args.world, mean, 1)
    print(f"after:  theta = {np.round(mean, 3).tolist()}, mean slot error {after:.3f} m; "
          f"mission GMAE {hx:.3f}/{hy:.3f} m (goal reached: {ok})")
    return (before, gx, gy), (after, hx, hy)


if __name__ == "__main__":
    main()
