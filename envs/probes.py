"""Probe environments: tiny, physics-free problems with a known optimum, for checking learners.

They take a real morphology's graph (node count, types, mask) and replace its physics, so any
policy runs on them unchanged and a learning test costs seconds instead of an MJX compile.

  bandit    one-step episodes (always terminal). Node features are fresh N(0, 1) draws; the
            reward is 1 - mean over actuated nodes of (a_i - t_i)^2 with t_i = 0.6 tanh(2 x_i0),
            so the optimal action is t (reward 1) and Q(s, a) is the reward itself.
  constant  reward 1 every step, never terminal, truncated every `episode_length` steps; the
            features are fresh noise, so time is unobservable and the value of every state is
            exactly 1 / (1 - gamma) when truncation is bootstrapped (less if it were treated as
            termination).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import State

from amorph import graph
from envs.batch import GraphObs
from envs.morphology import Morphology

PROBES = ("bandit", "constant")


class ProbeEnv:
    """The MultiMorphEnv interface over one morphology's graph with probe dynamics."""

    scheme = "probe"

    def __init__(self, kind: str, morph: Morphology, num_envs: int, feature_size: int = 4, episode_length: int = 3):
        if kind not in PROBES:
            raise ValueError(f"unknown probe {kind!r}; choose one of {', '.join(PROBES)}")
        self.kind, self.num_envs, self.feature_size = kind, num_envs, feature_size
        self.morphologies = [morph]
        self.max_nodes = morph.num_nodes
        self.episode_length = 1 if kind == "bandit" else episode_length
        self.morph_id = np.zeros(num_envs, np.int32)
        padded = graph.padded(self.morphologies, "none", self.max_nodes)
        self.node_mask = padded["mask"]
        self.actuated = jnp.asarray(padded["node_types"][0] != 0)

    @property
    def batch_size(self) -> int:
        return self.num_envs

    @property
    def names(self) -> list[str]:
        return [f"{self.kind}:{self.morphologies[0].name}"]

    def target(self, nodes: jax.Array) -> jax.Array:
        """[B, N] the bandit's optimal action."""
        return 0.6 * jnp.tanh(2.0 * nodes[..., 0]) * self.actuated

    def _obs(self, key) -> GraphObs:
        nodes = jax.random.normal(key, (self.num_envs, self.max_nodes, self.feature_size))
        mask = jnp.asarray(self.node_mask[self.morph_id])
        return GraphObs(nodes * mask[..., None], mask, jnp.asarray(self.morph_id))

    def reset(self, rng: jax.Array) -> State:
        k_obs, k_next = jax.random.split(rng)
        obs = self._obs(k_obs)
        zeros = jnp.zeros(self.num_envs)
        info = {
            "rng": k_next,
            "steps": jnp.zeros(self.num_envs, jnp.int32),
            "truncation": zeros,
            "return": zeros,
            "final_return": zeros,
            "final_length": jnp.zeros(self.num_envs, jnp.int32),
            "last_obs": obs.nodes,
        }
        return State(None, obs, zeros, zeros, {}, info)

    def step(self, state: State, action: jax.Array) -> State:
        k_obs, k_next = jax.random.split(state.info["rng"])
        steps = state.info["steps"] + 1
        if self.kind == "bandit":
            err = jnp.square(jnp.clip(action, -1, 1) - self.target(state.obs.nodes)) * self.actuated
            reward = 1.0 - err.sum(-1) / self.actuated.sum()
            done, truncation = jnp.ones(self.num_envs), jnp.zeros(self.num_envs)
        else:
            reward = jnp.ones(self.num_envs)
            done = (steps >= self.episode_length).astype(jnp.float32)
            truncation = done
        ret = state.info["return"] + reward
        info = {
            "rng": k_next,
            "steps": jnp.where(done > 0, 0, steps),
            "truncation": truncation,
            "return": jnp.where(done > 0, 0.0, ret),
            "final_return": ret,
            "final_length": steps,
            "last_obs": self._obs(k_obs).nodes,
        }
        return State(None, self._obs(k_obs), reward, done, {}, info)
