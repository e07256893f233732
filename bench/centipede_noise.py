"""How long centipede_n stays up, and what it earns, under Gaussian actions of a given spread.

PPO starts from a policy whose actions are N(mean, 1) (log-std 0, SPEC §4). This measures, in C
MuJoCo with the XML's own settings, what such noise does to an episode before any learning: the
episode length and return (SPEC §2.1's reward: forward velocity of the last torso, control cost
(2/n)·Σa², contact cost, alive bonus 1) for zero actions and for N(0, std²) actions clipped to
±1, over start states drawn as the environment draws them (redrawn until they pass the checks).

    python bench/centipede_noise.py --size 20 --stds 0 0.2 0.4 1 --episodes 20
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from centipede_contacts import _model, alive, reset, torso_ids


def episodes(n: int, std: float, count: int, seed: int = 0) -> dict:
    import mujoco  # noqa: PLC0415

    m = _model(n)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    torsos = torso_ids(m)
    last = torsos[-1]
    lengths, returns, costs = [], [], []
    for _ in range(count):
        reset(m, d, rng)
        while not alive(d, torsos):
            reset(m, d, rng)
        ret = cost = 0.0
        steps = 0
        while steps < 1000:  # the episode cap
            steps += 1
            a = np.clip(std * rng.standard_normal(m.nu), -1.0, 1.0)
            d.ctrl[:] = a
            x0 = d.xipos[last, 0]
            for _ in range(5):  # frame skip
                mujoco.mj_step(m, d)
            mujoco.mj_rnePostConstraint(m, d)  # fills cfrc_ext
            ctrl = 2.0 / n * float(np.sum(a**2))
            contact = 2e-3 / n * float(np.sum(np.clip(d.cfrc_ext, -1, 1) ** 2))
            ret += (d.xipos[last, 0] - x0) / (5 * m.opt.timestep) - ctrl - contact + 1.0
            cost += ctrl
            if not alive(d, torsos):
                break
        lengths.append(steps)
        returns.append(ret)
        costs.append(cost / steps)
    return {
        "centipede": n,
        "std": std,
        "episodes": count,
        "length_median": float(np.median(lengths)),
        "length_range": [int(min(lengths)), int(max(lengths))],
        "return_median": round(float(np.median(returns)), 1),
        "control_cost_per_step": round(float(np.mean(costs)), 3),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=20)
    p.add_argument("--stds", type=float, nargs="+", default=[0.0, 0.2, 0.4, 1.0])
    p.add_argument("--episodes", type=int, default=20)
    args = p.parse_args()
    for std in args.stds:
        print(json.dumps(episodes(args.size, std, args.episodes)), flush=True)


if __name__ == "__main__":
    main()
