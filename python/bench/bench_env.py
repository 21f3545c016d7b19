"""Speed of skyguide from Python (one process; medians of --repeats).

  FormationEnv on WORLD, 5 and 10 followers, pinned to one core: simulated seconds per
      wall second while a numpy slot-tracking policy flies it at the control rate
      (Python's cost included);
  VectorFormationEnv, 8 environments on --threads threads and every core the process
      may use: environment steps per second against a VectorFormationEnv of one, and
      against the same 8 on one thread (what the threads add, Python's per-call cost
      shared out aside);
  a Python law, pinned to one core: its cost per control tick over apf's (a Mission
      flown by each for the same ticks).

    python python/bench/bench_env.py --world forest.ron --steps 2000 --repeats 3 --json out.json
"""

import argparse
import json
import os
import statistics
import time

import numpy as np

import skyguide
from skyguide.gym import FormationEnv, VectorFormationEnv, slot_tracking_action


def env_rtf(world, steps):
    env = FormationEnv(world, max_episode_steps=steps)
    obs, _ = env.reset(seed=1)
    n, u = env.followers, env.u_max
    done_steps = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        obs, _, term, trunc, _ = env.step(slot_tracking_action(obs, n, u))
        done_steps += 1
        if term or trunc:
            obs, _ = env.reset(seed=1)
    wall = time.perf_counter() - t0
    return done_steps * env.dt / wall, done_steps / wall


def vec_throughput(world, num_envs, steps, threads):
    venv = VectorFormationEnv(world, num_envs=num_envs, max_episode_steps=steps, threads=threads)
    obs, _ = venv.reset(seed=1)
    n, u = venv.followers, venv.u_max
    t0 = time.perf_counter()
    for _ in range(steps):
        acts = slot_tracking_action(obs, n, u)
        obs, *_ = venv.step(acts)
    return num_envs * steps / (time.perf_counter() - t0)


def law_overhead(world, ticks):
    def slots(followers, ref):
        return ref["slot_velocities"] + (ref["slots"] - followers)

    skyguide.register_law("bench_py_slots", slots)
    w = skyguide.World.load(world)
    per_control = w.sim.physics_hz // w.sim.control_hz
    out = {}
    for law in ("apf", "bench_py_slots"):
        m = skyguide.Mission(w, law=law, seed=1)
        t0 = time.perf_counter()
        m.step(ticks)
        out[law] = time.perf_counter() - t0
    return (out["bench_py_slots"] - out["apf"]) / (ticks / per_control) * 1e6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", default="forest.ron")
    ap.add_argument("--steps", type=int, default=2000, help="control steps per measurement")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json")
    a = ap.parse_args()
    w5 = skyguide.World.load(a.world)
    w10 = w5.with_changes(formation={"followers": 10})
    med = lambda f: statistics.median(f() for _ in range(a.repeats))
    cores = os.sched_getaffinity(0)
    # The single environment and the law on one core, as the targets are stated.
    os.sched_setaffinity(0, {min(cores)})
    res = {
        "world": a.world,
        "env_rtf_5": med(lambda: env_rtf(w5, a.steps)[0]),
        "env_rtf_10": med(lambda: env_rtf(w10, a.steps)[0]),
        "python_law_us_per_control_tick": med(lambda: law_overhead(a.world, 20 * a.steps)),
    }
    # The vector environment on every core this process may use.
    os.sched_setaffinity(0, cores)
    res["cores"] = len(cores)
    res["vec1_steps_per_s"] = med(lambda: vec_throughput(w5, 1, a.steps // 4, 1))
    res["vec8_steps_per_s"] = med(lambda: vec_throughput(w5, 8, a.steps // 4, a.threads))
    res["vec8_1thread_steps_per_s"] = med(lambda: vec_throughput(w5, 8, a.steps // 4, 1))
    res["vec8_speedup"] = res["vec8_steps_per_s"] / res["vec1_steps_per_s"]
    res["vec8_thread_speedup"] = res["vec8_steps_per_s"] / res["vec8_1thread_steps_per_s"]
    print(f"FormationEnv {a.world}, 5 followers:  {res['env_rtf_5']:.0f}x real time (target >= 100x; gym-pybullet-drones 2.1-2.3x for 10)")
    print(f"FormationEnv {a.world}, 10 followers: {res['env_rtf_10']:.0f}x real time (target >= 50x)")
    print(f"VectorFormationEnv 8 envs on {a.threads} threads, {res['cores']} cores: {res['vec8_speedup']:.2f}x the steps/s of one (target >= 1.6x); "
          f"{res['vec8_thread_speedup']:.2f}x the same 8 on one thread")
    print(f"Python law: {res['python_law_us_per_control_tick']:.1f} us per control tick over apf's")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=2)


if __name__ == "__main__":
    main()
