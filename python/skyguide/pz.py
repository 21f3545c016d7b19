"""A PettingZoo ``ParallelEnv`` over :class:`skyguide.gym.FormationEnv`: one agent per
follower UAV (``uav_1`` ... ``uav_n``, node order), each commanding its own velocity.

Each agent observes its own 8 values of the FormationEnv observation (measured position
and velocity, slot position and velocity, relative to T_r) and the 6 shared ones; each
receives the team's reward (the formation's slot error, progress and penalties are
shared); all agents end together.
"""

from __future__ import annotations

from typing import Optional, Union

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import World
from .gym import FormationEnv


class FormationParallelEnv(ParallelEnv):
    metadata = {"name": "skyguide_formation_v0", "render_modes": []}

    def __init__(self, world: Union[World, str] = "narrow_gap.ron",
                 max_episode_steps: Optional[int] = None, reward_weights: Optional[dict] = None):
        self._env = FormationEnv(world, max_episode_steps, reward_weights)
        n = self._env.followers
        self.possible_agents = [f"uav_{i + 1}" for i in range(n)]
        self.agents = []
        self._obs_space = spaces.Box(-np.inf, np.inf, (14,), dtype=np.float64)
        self._act_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float64)

    def observation_space(self, agent):
        return self._obs_space

    def action_space(self, agent):
        return self._act_space

    def _split(self, obs):
        n = len(self.possible_agents)
        shared = obs[8 * n:]
        return {a: np.concatenate([obs[8 * i: 8 * i + 8], shared])
                for i, a in enumerate(self.possible_agents)}

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None):
        obs, info = self._env.reset(seed=seed, options=options)
        self.agents = list(self.possible_agents)
        return self._split(obs), {a: dict(info) for a in self.agents}

    def step(self, actions):
        a = np.concatenate([np.asarray(actions.get(ag, np.zeros(2)), dtype=np.float64).reshape(2)
                            for ag in self.possible_agents])
        obs, r, term, trunc, info = self._env.step(a)
        agents = list(self.agents)
        if term or trunc:
            self.agents = []
        return (self._split(obs), {ag: r for ag in agents}, {ag: term for ag in agents},
                {ag: trunc for ag in agents}, {ag: info for ag in agents})
