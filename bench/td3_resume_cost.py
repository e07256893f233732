"""What going on from a lean export costs a TD3 run, against the other two ways it can go on.

A TD3 job that moves to another machine leaves its replay buffer behind (GBs), and, carried lean
(experiments/run.py --pack), also its optimiser state and target networks. This trains a small
TD3 run on cheetah_2_back (MLP policy, as tests/test_td3.py's learning test), stops it halfway,
and continues it four ways from the same point: from its checkpoint (exact: the same as never
stopping), from its full portable export (empty buffer), from a lean export (empty buffer, fresh
Adam, targets set to the parameters), and from a lean export with `td3.refill_updates` (`--refill`
updates that collect with the policy before gradient steps resume; the run's config.json is given
the setting, which changes nothing before the stop). It prints each way's mean reward per control
step over the first and the last updates after the stop, mean over seeds.

    python bench/td3_resume_cost.py --updates 40 --seeds 2
"""

from __future__ import annotations

import amorph.xla_flags  # noqa: F401  (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import pathlib  # noqa: E402
import shutil  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # train.py
import train  # noqa: E402
from amorph import checkpoint  # noqa: E402
from amorph.algos.td3 import TD3Config  # noqa: E402
from amorph.config import Config  # noqa: E402
from amorph.models import PolicyConfig  # noqa: E402
from plot import read_curve  # noqa: E402

STEPS_PER_UPDATE = 256  # 16 environments x 16 steps


def config(updates: int, seeds: int) -> Config:
    return Config(
        morphologies=("cheetah_2_back",),
        algo="td3",
        total_steps=updates * STEPS_PER_UPDATE,
        checkpoint_every=10_000,
        seeds=seeds,
        policy=PolicyConfig(kind="mlp"),
        td3=TD3Config(
            num_envs=16, batch_size=100, warmup=256, replay_size=100_000, steps_per_update=16, lr=1e-3, max_grad_norm=1
        ),
    )


def rewards(run_dir: pathlib.Path, seeds: int) -> np.ndarray:
    """[seeds, updates] reward per control step."""
    return np.stack([read_curve(run_dir / f"seed_{s}", "step_reward")[1] for s in range(seeds)])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--updates", type=int, default=40)
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--window", type=int, default=5, help="updates averaged after the stop and at the end")
    p.add_argument("--refill", type=int, default=5, help="td3.refill_updates of the fourth way")
    args = p.parse_args()
    cfg, half = config(args.updates, args.seeds), args.updates // 2
    root = pathlib.Path(tempfile.mkdtemp())
    train.run(cfg, root / "checkpoint", resume=False, max_updates=half)
    for way in ("export", "lean"):
        shutil.copytree(root / "checkpoint", root / way, ignore=shutil.ignore_patterns("checkpoints"))
    for seed_dir in checkpoint.seed_dirs(cfg, root / "lean"):
        export = checkpoint.latest_export(seed_dir)
        export.write_bytes(checkpoint.lean_export(export.read_bytes()))
    refill = f"lean+refill{args.refill}"
    shutil.copytree(root / "lean", root / refill)
    refilled = dataclasses.replace(cfg, td3=dataclasses.replace(cfg.td3, refill_updates=args.refill))
    checkpoint.write_config(root / refill, refilled)
    before = rewards(root / "checkpoint", args.seeds)[:, half - args.window : half].mean()
    for way in ("checkpoint", "export", "lean", refill):
        train.run(checkpoint.read_config(root / way), root / way, resume=True)
        after = rewards(root / way, args.seeds)[:, half:]
        row = {
            "way": way,
            "updates": args.updates,
            "stopped_after": half,
            "seeds": args.seeds,
            "reward_before_stop": round(float(before), 3),
            "reward_first_after": round(float(after[:, : args.window].mean()), 3),
            "reward_last": round(float(after[:, -args.window :].mean()), 3),
            "reward_last_per_seed": [round(float(x), 3) for x in after[:, -args.window :].mean(axis=1)],
        }
        print(json.dumps(row), flush=True)
    shutil.rmtree(root)


if __name__ == "__main__":
    main()
