"""Milliseconds of one policy forward and one forward + backward on a batch of observations.

    python bench/policy_cost.py --sets centipede_20 --kinds nervenet transformer --batch 4096

Observations come from the environment's reset (so the graph, padding and node types are the
benchmark's own); the backward pass is the gradient of the mean squared action mean, the shape
of every learner's policy step. One JSON line per kind; run it on the device that trains.
"""

from __future__ import annotations

import amorph.xla_flags  # noqa: F401  (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402

import envs  # noqa: E402
from amorph.models import GraphSpec, PolicyConfig, make_policy  # noqa: E402
from envs.batch import GraphObs  # noqa: E402


def _timed(fn, *args, repeats: int) -> float:
    jax.block_until_ready(fn(*args))
    start = time.perf_counter()
    for _ in range(repeats):
        out = fn(*args)
    jax.block_until_ready(out)
    return (time.perf_counter() - start) / repeats * 1000


def policy_cost(names: list[str], kind: str, batch: int, repeats: int = 10) -> dict:
    env = envs.make(names, num_envs=1, reset_pool=1)
    obs = jax.jit(env.reset)(jax.random.PRNGKey(0)).obs
    rows = jnp.arange(batch) % env.batch_size
    obs = GraphObs(obs.nodes[rows], obs.mask[rows], obs.morph_id[rows])
    topology = "none" if kind == "transformer" else "morphology"
    policy = make_policy(PolicyConfig(kind=kind, topology=topology), GraphSpec.from_env(env, topology))
    params = policy.init(jax.random.PRNGKey(1), obs)
    forward = jax.jit(lambda p, o: policy.apply(p, o)[0])
    grad = jax.jit(jax.grad(lambda p, o: jnp.mean(jnp.square(policy.apply(p, o)[0]))))
    return {
        "sets": names,
        "kind": kind,
        "batch": batch,
        "nodes": env.max_nodes,
        "device": jax.devices()[0].device_kind,
        "forward_ms": round(_timed(forward, params, obs, repeats=repeats), 2),
        "forward_backward_ms": round(_timed(grad, params, obs, repeats=repeats), 2),
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", nargs="+", default=["centipede_20"])
    parser.add_argument("--kinds", nargs="+", default=["mlp", "nervenet", "transformer", "smp"])
    parser.add_argument("--batch", type=int, default=4096)
    parser.add_argument("--repeats", type=int, default=10)
    args = parser.parse_args(argv)
    for kind in args.kinds:
        print(json.dumps(policy_cost(args.sets, kind, args.batch, args.repeats)), flush=True)


if __name__ == "__main__":
    main()
