"""What both learners share: per-morphology episode metrics and cross-device reductions.

Data parallelism: train.py runs a learner's `update` under `jax.shard_map` over the local
devices, each device with its own environments (the same morphologies, `num_envs` each) and a
replica of the parameters. A learner built with `axis_name` averages its gradients, normaliser
statistics and metrics over that axis, so the replicas stay identical. With one device
`axis_name` is None and every reduction is the identity.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np


def pmean(tree, axis_name: str | None):
    return tree if axis_name is None else jax.lax.pmean(tree, axis_name)


def psum(tree, axis_name: str | None):
    return tree if axis_name is None else jax.lax.psum(tree, axis_name)


def episode_metrics(env, done, final_return, final_length, reward, axis_name: str | None = None) -> dict:
    """Per-morphology [K] count of finished episodes, their mean return and length (control steps)
    and the mean reward per control step, from [T, B] arrays of a rollout (summed over devices)."""
    k = len(env.morphologies)
    onehot = jax.nn.one_hot(jnp.asarray(np.asarray(env.morph_id)), k)  # [B, K]
    ended = psum(jnp.einsum("tb,bk->k", done, onehot), axis_name)
    total = psum(jnp.einsum("tb,bk->k", done * final_return, onehot), axis_name)
    length = psum(jnp.einsum("tb,bk->k", done * final_length, onehot), axis_name)
    step_reward = pmean(jnp.einsum("tb,bk->k", reward, onehot) / (reward.shape[0] * onehot.sum(0)), axis_name)
    per_episode = 1.0 / jnp.maximum(ended, 1.0)
    return {
        "episodes": ended,
        "episode_return": total * per_episode,
        "episode_length": length * per_episode,
        "step_reward": step_reward,
    }


def action_mask(spec, obs) -> jax.Array:
    """Real, actuated nodes: the root's output is discarded by the environment."""
    types = jnp.asarray(spec.node_types)[obs.morph_id]
    return obs.mask & (types != 0)


def device_keys(key: jax.Array, device) -> tuple[jax.Array, jax.Array]:
    """A lane's keys on `device`: for its environments' start states and for its run (sampling)."""
    k_env, k_run = jax.random.split(jax.random.fold_in(key, device))
    return k_env, k_run


def lane_graph(env_state, variant, num_morphs: int):
    """`env_state` for lane `variant` of a topology sweep: its observations' morph ids offset by
    variant * K, so that the policy gathers that topology's rows of the stacked spec
    (models.sweep_spec). `kept_graph` keeps them so through every step."""
    obs = env_state.obs
    return env_state.replace(obs=obs.replace(morph_id=obs.morph_id + variant * num_morphs))


def kept_graph(before, after):
    """`after` (env.step of `before`) with `before`'s morph ids: a sweep lane's graph stays its own."""
    return after.replace(obs=after.obs.replace(morph_id=before.obs.morph_id))
