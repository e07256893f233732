"""A first look at amorph: build one MJX batch over several robots, step it, report.

    python demo.py                       # walker++ training set, 4 x 8 environments, CPU friendly
    python demo.py --morphologies walker_7_main hopper_3 path/to/robot.xml --num-envs 16

Steps the batch with random actions inside one jitted `lax.scan`, prints steps per second and the
mean per-step reward of each morphology, and writes both to a CSV file.
"""

from __future__ import annotations

import amorph.xla_flags  # (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse
import csv
import pathlib
import time

import jax  # noqa: E402
import numpy as np  # noqa: E402

import envs  # noqa: E402


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--morphologies", nargs="+", default=["walker++"], help="names, benchmarks or XML paths")
    parser.add_argument("--num-envs", type=int, default=8, help="environments per morphology")
    parser.add_argument("--steps", type=int, default=200, help="control steps")
    parser.add_argument("--out", default="runs/demo/steps.csv")
    args = parser.parse_args(argv)
    amorph.xla_flags.use_compilation_cache()

    env = envs.make(args.morphologies, num_envs=args.num_envs)
    print(
        f"{env.batch_size} environments over {env.names}; nodes padded to {env.max_nodes}, "
        f"{env.feature_size} features per node ({env.scheme})"
    )

    def body(state, key):
        action = jax.random.uniform(key, (env.batch_size, env.max_nodes), minval=-1.0, maxval=1.0)
        state = env.step(state, action)
        return state, (state.reward, state.done)

    rollout = jax.jit(lambda s, k: jax.lax.scan(body, s, jax.random.split(k, args.steps)))
    state = jax.jit(env.reset)(jax.random.PRNGKey(0))
    start = time.perf_counter()
    state, (reward, done) = jax.block_until_ready(rollout(state, jax.random.PRNGKey(1)))
    elapsed = time.perf_counter() - start
    rate = env.batch_size * args.steps / elapsed
    print(
        f"{args.steps} control steps x {env.batch_size} envs in {elapsed:.1f} s "
        f"(compilation included): {rate:.0f} steps/s"
    )
    reward, done = np.asarray(reward), np.asarray(done)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["morphology", "mean_step_reward", "episodes_ended", "steps_per_s"])
        for k, name in enumerate(env.names):
            cols = env.morph_id == k
            row = [name, f"{reward[:, cols].mean():.3f}", int(done[:, cols].sum()), f"{rate:.0f}"]
            writer.writerow(row)
            print(f"  {name:24s} mean reward per step {row[1]:>8s}  episodes ended {row[2]}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
