"""Figure 5.6's sweep job against its sets' own jobs, on the jobs' real configuration.

`experiments/run.py`'s `ch5-frozen` job trains the five frozen sets side by side (15 lanes: 5 sets
x 3 seeds, Snowflake on centipede_6); the CPU experiments ran each set as a job of its own
(`run.FROZEN_JOBS`). This builds both from the commands run.py gives them, trains the sweep and the
chosen sets alone for a few updates, and prints, per set, the largest difference between the
sweep's lane of seed 0 and the set's own run of seed 0: in the parameters (relative to the largest
parameter) and in the frozen groups (which must not move at all). As the yardstick for what
vmapping alone does to float32 rounding (Adam's steps amplify it), it also prints the same
difference for seed 0 of the set's own job run with two seeds vmapped, no sweep.

    python bench/sweep_lanes_check.py --updates 3 --sets train-updater train-all
"""

from __future__ import annotations

import amorph.xla_flags  # noqa: F401  (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import dataclasses  # noqa: E402
import pathlib  # noqa: E402
import sys  # noqa: E402

import jax  # noqa: E402
import numpy as np  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # train.py
sys.path.insert(0, str(ROOT / "experiments"))  # run.py
import run  # noqa: E402

import train  # noqa: E402
from amorph import config as config_lib  # noqa: E402


def _config(job: run.Job) -> config_lib.Config:
    argv = run.command(job, "unused", 10_000_000, "full")[2:]
    config = config_lib.from_args(config_lib.parser("check").parse_args(argv))
    return train.resolve_devices(dataclasses.replace(config, seeds=1))  # seed 0 of each set: lane i is set i


def _max_diff(a, b) -> float:
    """The largest |a - b| over two parameter trees of one structure."""
    return max(float(np.abs(x - y).max()) for x, y in zip(jax.tree.leaves(a), jax.tree.leaves(b), strict=True))


def _trained(config: config_lib.Config, updates: int):
    runner = train.lifted(config)
    state, update = runner.init(), runner.update()
    before = jax.tree.map(np.asarray, state.params["policy"])
    for _ in range(updates):
        state, _ = update(state)
    return runner, before, state


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--updates", type=int, default=3)
    p.add_argument("--sets", nargs="+", default=list(run.FROZEN), choices=list(run.FROZEN))
    args = p.parse_args(argv)
    (sweep_job,) = run.EXPERIMENTS["ch5-frozen"]
    sweep = _config(sweep_job)
    runner, _, state = _trained(sweep, args.updates)
    alone_jobs = {j.name.removeprefix("centipede_6-"): j for j in run.FROZEN_JOBS}
    worst = 0.0
    for name in args.sets:
        lane = list(run.FROZEN).index(name)  # one seed per set: lane i is set i
        own_config = _config(alone_jobs[name])
        _, before, single = _trained(own_config, args.updates)
        swept = jax.tree.map(np.asarray, runner.seed_slice(state, lane).params["policy"])
        own = jax.tree.map(np.asarray, single.params["policy"])
        scale = max(float(np.abs(x).max()) for x in jax.tree.leaves(own))
        diff = _max_diff(swept, own)
        two_runner, _, two = _trained(dataclasses.replace(own_config, seeds=2), args.updates)
        vmapped = _max_diff(jax.tree.map(np.asarray, two_runner.seed_slice(two, 0).params["policy"]), own)
        frozen = [g for g in run.FROZEN[name].split(",") if g]
        net, start = swept["params"]["body"]["net"], before["params"]["body"]["net"]
        moved = max((_max_diff(net[g], start[g]) for g in frozen), default=0.0)
        print(
            f"{name}: after {args.updates} updates, lane vs own run: max |diff| {diff:.2e} "
            f"({diff / scale:.1e} of the largest parameter); frozen groups moved by {moved:.1e}; "
            f"seed 0 of the set's own job with 2 seeds vmapped vs alone: {vmapped:.2e}",
            flush=True,
        )
        worst = max(worst, diff / scale)
    print(f"largest relative difference over the sets: {worst:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
