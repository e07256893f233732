"""Milliseconds per TD3 critic step (a round's share of critic and actor work) on a full replay.

    python bench/td3_cost.py --preset amorpheus-walker++ --unroll 1 4 16

The learner is train.py's (the preset's policy, critics, batch and update-to-data ratio); the
replay is filled with random transitions of the benchmark's own shapes, so the gradient loop is
timed alone, without the environment. One JSON line per unroll value; XLA flags given in
XLA_FLAGS apply to every line (run it again with other flags to compare them).
"""

from __future__ import annotations

import amorph.xla_flags  # noqa: F401  (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import pathlib  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import jax  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # train.py
import train  # noqa: E402
from amorph import config as config_lib  # noqa: E402


def filled(replay, key):
    """The replay with every row written: random features, actions in [-1, 1], small rewards."""
    leaves = {"obs": replay.obs, "next_obs": replay.next_obs, "action": replay.action, "reward": replay.reward}
    keys = dict(zip(leaves, jax.random.split(key, len(leaves)), strict=True))
    new = {k: jax.random.uniform(keys[k], x.shape, minval=-1.0, maxval=1.0) for k, x in leaves.items()}
    size = replay.reward.shape[0]
    return replay.replace(**new, pos=replay.pos * 0, size=replay.size * 0 + size)


def td3_cost(config: config_lib.Config, unroll: int, repeats: int) -> dict:
    config = dataclasses.replace(config, td3=dataclasses.replace(config.td3, unroll=unroll))
    learner = train.build(config)
    state = learner.init(jax.random.PRNGKey(0))
    replay = jax.jit(filled)(state.replay, jax.random.PRNGKey(1))
    carry = (state.params, state.target, state.opt_state)
    step = jax.jit(learner.train)
    start = time.perf_counter()
    carry, _ = jax.block_until_ready(step(replay, carry, jax.random.PRNGKey(2)))
    first = time.perf_counter() - start
    start = time.perf_counter()
    for i in range(repeats):
        carry, _ = step(replay, carry, jax.random.PRNGKey(3 + i))
    jax.block_until_ready(carry)
    seconds = (time.perf_counter() - start) / repeats
    critic_steps = learner.rounds * config.td3.policy_delay
    return {
        "morphologies": list(config.morphologies),
        "policy": config.policy.kind,
        "unroll": unroll,
        "batch_per_morphology": config.td3.batch_size,
        "critic_steps": critic_steps,
        "ms_per_critic_step": round(seconds / critic_steps * 1000, 3),
        "first_call_s": round(first, 1),
        "xla_flags": os.environ.get("XLA_FLAGS", ""),
        "device": jax.devices()[0].device_kind,
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", default="amorpheus-walker++")
    parser.add_argument("--num-envs", type=int, default=16, help="environments per morphology")
    parser.add_argument("--updates-per-step", type=float, default=0.0625)
    parser.add_argument("--unroll", nargs="+", type=int, default=[1, 4, 16])
    parser.add_argument("--replay-size", type=int, default=None, help="transitions per morphology")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    amorph.xla_flags.use_compilation_cache()
    base = config_lib.PRESETS[args.preset]
    td3 = dataclasses.replace(base.td3, num_envs=args.num_envs, updates_per_step=args.updates_per_step)
    if args.replay_size:
        td3 = dataclasses.replace(td3, replay_size=args.replay_size)
    config = dataclasses.replace(base, td3=td3, physics="fast")
    for unroll in args.unroll:
        print(json.dumps(td3_cost(config, unroll, args.repeats)), flush=True)


if __name__ == "__main__":
    main()
