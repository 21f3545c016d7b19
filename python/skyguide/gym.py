"""Gymnasium environments: the followers of a skyguide mission flown by an agent.

``FormationEnv(world)``
    One mission per episode, stepped at the world's control rate (``sim.control_hz``);
    the UAVs, the UGVs, the sensors and the reference are the same as in
    ``skyguide world``, only the formation law is the agent.

Action
    ``Box(-1, 1, (2n,))`` for n followers: follower i's velocity command is
    ``u_max * action[2i:2i+2]`` (m/s), u_max the command bound every law has (twice the
    planner's ``v_max``).

Observation
    ``Box(-inf, inf, (8n + 6,))``: for each follower i, 8 values — its measured position
    relative to the reference leader T_r(t) (2), its velocity (2), its slot p_i*(t)
    relative to T_r(t) (2), its slot's velocity (2) — then T_r's velocity v_0 (2),
    cos ψ, sin ψ, F_r(t) and the share of T_r's duration elapsed.

Reward (weights as ``reward_weights``, defaults in :data:`REWARD_WEIGHTS`)
    ``-slot_error * mean_i |p_i - p_i*|`` (true positions, m)
    ``+ progress * (decrease of the formation centre's distance to the goal) / (v_max · dt)``
    ``- collision`` once when the episode ends on a collision (or another failure),
    ``- timeout`` once when it is truncated.

Episodes
    ``terminated`` on the goal or a failure (collision), ``truncated`` at the world's
    ``sim.time_limit`` or after ``max_episode_steps``. ``reset(seed=s)`` starts the mission
    ``skyguide.Mission(world, seed=s)`` starts (same start, same noise) and flies its
    first control period with zero commands (inside the starting hold), so that the
    first observation holds measurements and T_r(t); each action is then the command
    of the control tick right after the observation it answers. An episode with the
    same seed and actions is the same bit for bit.

``VectorFormationEnv(world, num_envs)`` steps ``num_envs`` missions in Rust on a thread
pool, the GIL released, with Gymnasium's default next-step autoreset.
"""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from . import World, _native, _world

#: Default reward weights: slot error, progress, collision, timeout.
REWARD_WEIGHTS = {"slot_error": 1.0, "progress": 0.1, "collision": 100.0, "timeout": 10.0}


def _weights(w: Optional[dict]) -> tuple:
    merged = dict(REWARD_WEIGHTS)
    for k, v in (w or {}).items():
        if k not in merged:
            raise ValueError(f"reward_weights: unknown term {k!r} (terms: {', '.join(merged)})")
        merged[k] = float(v)
    return tuple(merged[k] for k in REWARD_WEIGHTS)


def _info(err: float, stop: Optional[str], result: Optional[str]) -> dict:
    info: dict = {"slot_error": err}
    if stop is not None:
        info["stop"] = stop
    if result is not None:
        info["result"] = json.loads(result)
    return info


class FormationEnv(gymnasium.Env):
    """The followers' velocity commands of one skyguide mission (see the module doc)."""

    metadata = {"render_modes": []}

    def __init__(self, world: Union[World, str] = "narrow_gap.ron",
                 max_episode_steps: Optional[int] = None,
                 reward_weights: Optional[dict] = None):
        self.world = _world(world)
        self._core = _native.EnvCore(self.world._native, _weights(reward_weights), max_episode_steps)
        n, obs_len, self.u_max, self.dt = self._core.dims()
        self.followers = n
        self.action_space = spaces.Box(-1.0, 1.0, (2 * n,), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, (obs_len,), dtype=np.float64)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        mission_seed = int(seed) if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
        obs = self._core.reset(mission_seed)
        return obs, {"mission_seed": mission_seed}

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        obs, reward, terminated, truncated, err, stop, result = self._core.step(a)
        return obs, reward, terminated, truncated, _info(err, stop, result)

    @property
    def state(self) -> dict:
        """The mission's state as arrays (see :attr:`skyguide.Mission.state`)."""
        return self._core.state()


def slot_tracking_action(obs: np.ndarray, followers: int, u_max: float,
                         gain: float = 1.0, feedforward: float = 1.0) -> np.ndarray:
    """A reference action from an observation: each follower flies its slot's velocity
    (times ``feedforward``) plus ``gain`` times its offset from the slot, scaled to
    the action box. ``obs`` may be a batch (one row per environment)."""
    obs = np.asarray(obs)
    per = obs[..., : 8 * followers].reshape(*obs.shape[:-1], followers, 8)
    cmd = feedforward * per[..., 6:8] + gain * (per[..., 4:6] - per[..., 0:2])
    return np.clip(cmd.reshape(*obs.shape[:-1], 2 * followers) / u_max, -1.0, 1.0)


class VectorFormationEnv(VectorEnv):
    """``num_envs`` FormationEnvs of one world stepped together in Rust (threads, the
    GIL released), autoresetting on the next step as Gymnasium's vector API does by
    default: after an episode ends, the next ``step`` returns the new episode's first
    observation with reward 0 and ignores that row's action."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, world: Union[World, str] = "narrow_gap.ron", num_envs: int = 4,
                 max_episode_steps: Optional[int] = None,
                 reward_weights: Optional[dict] = None, threads: Optional[int] = None):
        self.world = _world(world)
        self._core = _native.VecEnvCore(self.world._native, num_envs, _weights(reward_weights),
                                        max_episode_steps, threads)
        self.num_envs, n, obs_len, self.u_max, self.dt = self._core.dims()
        self.followers = n
        self.single_action_space = spaces.Box(-1.0, 1.0, (2 * n,), dtype=np.float64)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, (obs_len,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, (num_envs, 2 * n), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, (num_envs, obs_len), dtype=np.float64)
        self._rng = np.random.default_rng()

    def _seeds(self) -> list:
        return [int(s) for s in self._rng.integers(0, 2**63 - 1, size=self.num_envs)]

    def reset(self, *, seed: Optional[Union[int, Sequence[int]]] = None,
              options: Optional[dict] = None):
        if seed is None:
            seeds = self._seeds()
        elif isinstance(seed, (int, np.integer)):
            self._rng = np.random.default_rng(int(seed))
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [int(s) for s in seed]
            self._rng = np.random.default_rng(seeds)
        obs = self._core.reset(seeds)
        return obs, {"mission_seed": np.array(seeds, dtype=np.int64)}

    def step(self, actions):
        a = np.ascontiguousarray(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1))
        obs, rew, term, trunc, err, stops, results = self._core.step(a, self._seeds())
        infos: dict[str, Any] = {"slot_error": np.array(err), "_slot_error": np.ones(self.num_envs, bool)}
        ended = np.array([s is not None for s in stops])
        if ended.any():
            infos["stop"] = np.array([s or "" for s in stops], dtype=object)
            infos["_stop"] = ended
            infos["result"] = np.array([json.loads(r) if r else None for r in results], dtype=object)
            infos["_result"] = ended
        return obs, np.array(rew), np.array(term), np.array(trunc), infos
