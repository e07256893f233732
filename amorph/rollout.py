"""The one evaluation rollout: a trained policy acting on a batch until every first episode is over.

eval.py takes the returns; amorph/render.py also keeps a per-step record for videos and
attention maps.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp


def first_episodes(env, policy, params, policy_input, key, steps: int, deterministic: bool = True, record=None):
    """(return [B] and length [B] (control steps) of each environment's first episode, per-step
    records [steps, ...] or None).

    `record(state, extras, alive, ret)`, if given, is called before every step with the state the
    policy acts on, the policy's extras, alive [B] (1 until the first episode ends) and the
    return so far [B]; what it returns is stacked over all `steps`. Without it the rollout stops
    as soon as every first episode is over (a policy that falls in 20 steps costs 20 steps, not
    the episode length). The two are different compiled programs, so their returns agree to
    float32 rounding, which over long episodes of a falling robot can still move one episode's
    return (docs/results.md, Table 6.1). `policy_input` is a `jax.tree_util.Partial`, as the
    learners' `policy_input` gives it; a plain function is wrapped.
    """
    if not isinstance(policy_input, jax.tree_util.Partial):
        policy_input = jax.tree_util.Partial(policy_input)
    return compiled(env, policy, steps, deterministic, record)(key, params, policy_input)


def compiled(env, policy, steps: int, deterministic: bool = True, record=None, over_runs: bool = False):
    """The jitted rollout `(key, params, policy_input) -> (returns, lengths, records)` of
    `first_episodes`; with `over_runs`, vmapped over a leading axis of `params` and `policy_input`
    (several checkpoints, e.g. seeds, from the same start states of `key`), each output with that
    axis in front.

    The parameters and the `policy_input` Partial are its arguments: captured in the function,
    their arrays would be constants of the compiled program, so that every checkpoint (every seed)
    compiled its own. Kept, it is traced once for all checkpoints of one environment and policy
    whose `policy_input` has the same function (eval.py keeps one per morphology).
    """

    def step(params, policy_input, carry, key):
        state, ret, length, alive = carry
        action, extras = policy.act(params, policy_input(state.obs), key, deterministic)
        out = None if record is None else record(state, extras, alive, ret)
        nxt = env.step(state, action)
        return (nxt, ret + alive * nxt.reward, length + alive, alive * (1.0 - nxt.done)), out

    def rollout(key, params, policy_input):
        key, k_reset = jax.random.split(key)
        zeros = jnp.zeros(env.batch_size)
        init = (env.reset(k_reset), zeros, zeros, jnp.ones(env.batch_size))
        keys = jax.random.split(key, steps)
        if record is not None:
            (_, ret, length, _), out = jax.lax.scan(functools.partial(step, params, policy_input), init, keys)
            return ret, length, out

        def running(loop):
            t, (_, _, _, alive) = loop
            return (t < steps) & jnp.any(alive > 0)

        def advance(loop):
            t, carry = loop
            return t + 1, step(params, policy_input, carry, keys[t])[0]

        _, (_, ret, length, _) = jax.lax.while_loop(running, advance, (0, init))
        return ret, length, None

    return jax.jit(jax.vmap(rollout, in_axes=(None, 0, 0)) if over_runs else rollout)
