"""The one evaluation rollout: a trained policy acting on a batch until every first episode is over.

eval.py takes the returns; amorph/render.py also keeps a per-step record for videos and
attention maps.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp


def first_episodes(env, policy, params, policy_input, key, steps: int, deterministic: bool = True, record=None):
    """(return [B] of each environment's first episode, per-step records [steps, ...] or None).

    `record(state, extras, alive, ret)`, if given, is called before every step with the state the
    policy acts on, the policy's extras, alive [B] (1 until the first episode ends) and the
    return so far [B]; what it returns is stacked over the steps. Runs in one jit.
    """

    def step(carry, key):
        state, ret, alive = carry
        action, extras = policy.act(params, policy_input(state.obs), key, deterministic)
        out = None if record is None else record(state, extras, alive, ret)
        nxt = env.step(state, action)
        return (nxt, ret + alive * nxt.reward, alive * (1.0 - nxt.done)), out

    def rollout(key):
        key, k_reset = jax.random.split(key)
        init = (env.reset(k_reset), jnp.zeros(env.batch_size), jnp.ones(env.batch_size))
        (_, ret, _), out = jax.lax.scan(step, init, jax.random.split(key, steps))
        return ret, out

    return jax.jit(rollout)(key)
