"""How saturated a tanh actor is: its output before the tanh at start states of its morphologies.

    python bench/actor_saturation.py RUN/seed_0 RUN/seed_1 ... [--morphologies walker_7_main]

For each run folder (one seed; its newest checkpoint or portable export) the policy acts on
`--episodes` start states of each morphology it trained on (or of `--morphologies`), and the
same parameters are applied without the output's tanh. One JSON line per run folder: the median
|output before tanh| over actuated nodes, and the fraction of actions with |action| > 0.99. An
actor whose outputs sit far out on the tanh (|output| of 10 gives a slope of 8e-9) gets almost
no gradient from its critic and stays where it is, whatever the critic learns. (train.py logs
the same fraction over each update's actor batches as `saturated_actions`.)
"""

from __future__ import annotations

import amorph.xla_flags  # noqa: F401  (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import pathlib  # noqa: E402
import sys  # noqa: E402

import jax  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # eval.py
import eval as evaluation  # noqa: E402
from amorph import checkpoint  # noqa: E402
from amorph.algos.common import action_mask  # noqa: E402
from amorph.algos.td3 import saturated_fraction  # noqa: E402
from amorph.models import make_policy  # noqa: E402


def saturation(policy, params, obs) -> dict:
    """Median |output before tanh| over the actuated nodes of `obs`, and the fraction of its actions
    beyond 0.99 in magnitude, for a policy with a tanh on its output."""
    if not policy.config.squashed:
        raise ValueError(f"the {policy.config.kind} policy has no tanh on its output")
    unsquashed = make_policy(dataclasses.replace(policy.config, squash=False), policy.spec)
    real = action_mask(policy.spec, obs)
    before = np.asarray(unsquashed.apply(params, obs)[0])[np.asarray(real)]
    return {
        "actions": int(real.sum()),
        "median_abs_before_tanh": round(float(np.median(np.abs(before))), 3),
        "saturated_fraction": round(float(saturated_fraction(policy.apply(params, obs)[0], real)), 3),
    }


def run_saturation(run_dir: pathlib.Path, targets: list[str], episodes: int, seed: int) -> dict:
    """`saturation` of a run folder's policy at `episodes` start states of each of `targets`."""
    _, env, policy, params, policy_input = evaluation.policy_for(run_dir, targets, episodes, None)
    obs = policy_input(jax.jit(env.reset)(jax.random.PRNGKey(seed)).obs)
    return {"run": str(run_dir), "morphologies": env.names, **saturation(policy, params, obs)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=pathlib.Path, help="run folders of one seed each")
    parser.add_argument("--morphologies", help="comma-separated; default: those the run trained on")
    parser.add_argument("--episodes", type=int, default=8, help="start states per morphology")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    for run in args.runs:
        targets = args.morphologies.split(",") if args.morphologies else list(checkpoint.read_config(run).morphologies)
        print(json.dumps(run_saturation(run, targets, args.episodes, args.seed)), flush=True)


if __name__ == "__main__":
    main()
