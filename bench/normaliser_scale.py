"""How a PPO run's observation normaliser scales what its policy sees: the trained policy's
deterministic first episodes, and for each node type and feature the raw features' mean and spread
over the steps each episode was alive, beside the mean and spread the normaliser divides by, the
fraction of values at the clip and the mean |scaled value|. Under statistics pooled over all nodes
(`--ppo.obs_norm feature`) a feature the root holds alone is scaled by every node's values; per
node type each type's own spread scales it to about 1.

    python bench/normaliser_scale.py RUN [--morphologies centipede_20] [--episodes 8] [--steps 400]
        [--types root] [--seed 0]

RUN: a one-seed PPO run folder (a seed_* folder of a multi-seed run). Prints one row per node type
and feature; `--types` keeps those types only (NODE_TYPES names).
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import jax
import numpy as np

from amorph import rollout
from envs.morphology import NODE_TYPES

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # eval.py
import eval as evaluation  # noqa: E402


def scales(run: str, targets: list[str], episodes: int, steps: int, seed: int) -> list[dict]:
    """One dict per (node type, feature) present in the batch: the raw values' mean and standard
    deviation over alive steps, the normaliser's mean and standard deviation for that type, the
    fraction of scaled values at the clip and their mean magnitude."""
    config, env, policy, params, policy_input = evaluation.policy_for(run, targets, episodes, steps)
    if config.algo != "ppo":
        raise SystemExit(f"{run} is a {config.algo} run: only PPO normalises its observations")
    normalizer, clip, table = policy_input.args

    def keep(state, extras, alive, ret):
        return state.obs.nodes, policy_input(state.obs).nodes, state.obs.morph_id, alive

    key = jax.random.PRNGKey(seed)
    _, _, out = rollout.first_episodes(env, policy, params, policy_input, key, steps, True, keep)
    raw, scaled, morph_id, alive = jax.device_get(out)
    types = np.asarray(table)[morph_id]  # [steps, B, N]
    real = np.asarray(policy.spec.mask)[morph_id] & (alive[..., None] > 0)
    mean, sd = np.asarray(normalizer.mean), np.sqrt(np.asarray(normalizer.var) + 1e-8)
    rows = []
    for t in np.unique(types[real]):
        pick = real & (types == t)
        x, z = raw[pick], scaled[pick]
        m, s = (mean[t], sd[t]) if mean.ndim == 2 else (mean, sd)
        for f in range(x.shape[-1]):
            rows.append(
                {
                    "type": NODE_TYPES[t],
                    "feature": f,
                    "raw_mean": x[:, f].mean(),
                    "raw_sd": x[:, f].std(),
                    "norm_mean": m[f],
                    "norm_sd": s[f],
                    "at_clip": np.mean(np.abs(z[:, f]) >= clip - 1e-6),
                    "mean_abs": np.abs(z[:, f]).mean(),
                }
            )
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run")
    p.add_argument("--morphologies", default=None, help="comma-separated; default: the run's own")
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--steps", type=int, default=400)
    p.add_argument("--types", default="", help="comma-separated NODE_TYPES names to keep (default: all)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    targets = args.morphologies.split(",") if args.morphologies else None
    if targets is None:
        from amorph import checkpoint  # noqa: PLC0415

        targets = list(checkpoint.read_config(pathlib.Path(args.run)).morphologies)
    keep = set(filter(None, args.types.split(",")))
    if unknown := keep - set(NODE_TYPES):
        raise SystemExit(f"unknown node types {sorted(unknown)}; known: {', '.join(NODE_TYPES)}")
    print("| type | feature | raw mean | raw sd | normaliser mean | normaliser sd | at the clip | mean abs scaled |")
    print("|---|---|---|---|---|---|---|---|")
    for r in scales(args.run, targets, args.episodes, args.steps, args.seed):
        if keep and r["type"] not in keep:
            continue
        print(
            f"| {r['type']} | {r['feature']} | {r['raw_mean']:.3f} | {r['raw_sd']:.3f} | {r['norm_mean']:.3f} | "
            f"{r['norm_sd']:.3f} | {r['at_clip']:.3f} | {r['mean_abs']:.2f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
