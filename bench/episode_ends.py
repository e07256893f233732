"""How a trained policy's deterministic first episodes end on planar robots (walker, hopper,
humanoid_2d: the SMP families, whose root is slide x, slide z, hinge y): per run and robot, the
episodes' control steps and return, and the torso's height (qpos[1]) and angle (qpos[2]) at the
last state the policy acted on, beside the robot's healthy height and the |angle| < 1 rule of its
termination, and its mean forward speed. Says which rule ends the episodes (a fall forward or
backward, a height out of bounds) where eval.py gives only the return.

    python bench/episode_ends.py RUN [RUN ...] --morphologies walker_3_main,walker_6_main \
        [--episodes 8] [--steps 1000] [--seed 0]

RUN: a one-seed run folder (a seed_* folder of a multi-seed run). Prints one row per run and robot.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import jax
import numpy as np

from amorph import rollout

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))  # eval.py
import eval as evaluation  # noqa: E402


def ends(run: str, targets: list[str], episodes: int, steps: int, seed: int) -> list[dict]:
    """One dict per robot: the first episodes' lengths and returns and the root's state at the
    last step each was alive (host arrays over the `episodes` environments)."""
    _, env, policy, params, policy_input = evaluation.policy_for(run, targets, episodes, steps)

    def keep(state, extras, alive, ret):
        return [d.qpos[:, :3] for d in state.pipeline_state]

    key = jax.random.PRNGKey(seed)
    returns, lengths, out = rollout.first_episodes(env, policy, params, policy_input, key, steps, True, keep)
    out, returns, lengths = jax.device_get((out, returns, lengths))
    rows = []
    for k, morph in enumerate(env.morphologies):
        at = slice(k * episodes, (k + 1) * episodes)
        root = np.asarray(out[k])  # [steps, episodes, 3]
        length = np.asarray(lengths[at]).astype(int)
        last = root[np.clip(length - 1, 0, steps - 1), np.arange(episodes)]
        rows.append(
            {
                "robot": morph.name,
                "healthy_z": morph.healthy_z,
                "length": length,
                "return": np.asarray(returns[at]),
                "height": last[:, 1],
                "angle": last[:, 2],
                "speed": (last[:, 0] - root[0, :, 0]) / np.maximum(length, 1) / env.robots[k].dt,
            }
        )
    return rows


MARGIN = {"angle": 0.1, "height": 0.05}  # how near a bound the last state the policy acted on is


def causes(length, height, angle, steps: int, healthy_z: tuple[float, float]) -> np.ndarray:
    """Per episode, which rule ended it, read from the last state the policy acted on (one control
    step before the end, so within MARGIN of the bound): "cap" (it ran `steps`), "angle+" / "angle-"
    (the torso tipped forward / backward to |angle| >= 1), "low" / "high" (the height left
    `healthy_z`), else "other" (a non-finite state, a hopper's state bound)."""
    lo, hi = healthy_z
    conditions = [
        length >= steps,
        angle >= 1 - MARGIN["angle"],
        angle <= MARGIN["angle"] - 1,
        height <= lo + MARGIN["height"],
        height >= hi - MARGIN["height"],
    ]
    return np.select(conditions, ["cap", "angle+", "angle-", "low", "high"], "other")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+")
    p.add_argument("--morphologies", required=True, help="comma-separated names")
    p.add_argument("--episodes", type=int, default=8)
    p.add_argument("--steps", type=int, default=1000, help="control steps at most")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    targets = [n for n in args.morphologies.split(",") if n]
    print(
        f"{'run':52s} {'robot':16s} {'steps':>6s} {'return':>8s} {'height':>7s} {'healthy':>13s} "
        f"{'angle':>7s} {'speed':>6s}  how they end"
    )
    for run in args.runs:
        for r in ends(run, targets, args.episodes, args.steps, args.seed):
            lo, hi = r["healthy_z"] or (-np.inf, np.inf)
            why = causes(r["length"], r["height"], r["angle"], args.steps, (lo, hi))
            counts = ", ".join(f"{w} {int((why == w).sum())}" for w in dict.fromkeys(why.tolist()))
            print(
                f"{run[-52:]:52s} {r['robot']:16s} {r['length'].mean():6.0f} {r['return'].mean():8.1f} "
                f"{r['height'].mean():7.3f} {f'({lo:g}, {hi:g})':>13s} {r['angle'].mean():7.3f} "
                f"{r['speed'].mean():6.2f}  {counts}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
