"""Train one policy on many morphologies.

    python train.py                                    # the default: a short CPU-sized PPO run
    python train.py --preset snowflake-centipede20     # a thesis experiment
    python train.py --policy.kind nervenet --morphologies walker++ --total_steps 1000000
    python train.py --resume runs/default-0            # continue a stopped run exactly

Writes RUN_DIR/config.json, RUN_DIR/checkpoints (orbax), RUN_DIR/progress.csv,
RUN_DIR/tensorboard and RUN_DIR/learning_curve.png.
"""

from __future__ import annotations

import os
import pathlib
import sys

if "--help" not in sys.argv and "-h" not in sys.argv:
    os.environ.setdefault("XLA_FLAGS", "--xla_cpu_use_fusion_emitters=false")  # MJX on CPU, see README

import jax  # noqa: E402

import envs  # noqa: E402
from amorph import checkpoint  # noqa: E402
from amorph import config as config_lib
from amorph.algos.ppo import PPO  # noqa: E402
from amorph.logging import RunLogger  # noqa: E402
from amorph.models import GraphSpec, make_policy  # noqa: E402


def build(config: config_lib.Config) -> PPO:
    env = envs.make(
        list(config.morphologies),
        num_envs=config.ppo.num_envs,
        split=config.split,
        physics=config.physics,
        episode_length=config.episode_length,
    )
    policy = make_policy(config.policy, GraphSpec.from_env(env, config.policy.topology))
    frozen = config.policy.frozen if config.policy.kind == "snowflake" else ()
    return PPO(env, policy, config.ppo, config.total_steps, frozen=frozen)


def run(config: config_lib.Config, run_dir: pathlib.Path, resume: bool, max_updates: int | None = None):
    """Train until the run's total_steps (or `max_updates` more updates); returns the TrainState."""
    jax.config.update("jax_compilation_cache_dir", str(pathlib.Path.home() / ".cache" / "amorph-jax"))
    learner = build(config)
    mngr = checkpoint.manager(run_dir)
    state = learner.init(jax.random.PRNGKey(config.seed))
    if resume:
        state = checkpoint.restore(mngr, state)
    else:
        checkpoint.write_config(run_dir, config)
    logger = RunLogger(run_dir, learner.env.names, resume)
    update = jax.jit(learner.update)
    done_here = 0
    print(
        f"{learner.env.batch_size} environments over {learner.env.names}; {learner.num_updates} updates of "
        f"{learner.steps_per_update} steps; policy {config.policy.kind}; run folder {run_dir}",
        flush=True,
    )
    while int(state.update) < learner.num_updates and (max_updates is None or done_here < max_updates):
        state, metrics = update(state)
        done_here += 1
        n = int(state.update)
        logger.log(n, int(state.env_steps), jax.device_get(metrics))
        if n % config.checkpoint_every == 0 or n == learner.num_updates:
            checkpoint.save(mngr, n, state)
    if int(state.update) != mngr.latest_step():  # stopped between checkpoints by max_updates
        checkpoint.save(mngr, int(state.update), state)
    print(f"learning curve: {logger.plot()}; checkpoint: {mngr.directory / str(mngr.latest_step())}")
    return state


def main(argv=None) -> None:
    args = config_lib.parser(__doc__.splitlines()[0]).parse_args(argv)
    if args.resume:
        run_dir = pathlib.Path(args.resume)
        config = checkpoint.read_config(run_dir)
    else:
        try:
            config = config_lib.from_args(args)
        except ValueError as err:
            sys.exit(f"config error: {err}")
        run_dir = pathlib.Path(args.run_dir or f"runs/{args.preset}-{config.seed}")
    run(config, run_dir, resume=bool(args.resume), max_updates=args.max_updates)


if __name__ == "__main__":
    main()
