"""Overlay learning curves of several runs: mean and standard error over the runs of each group.

    python plot.py --group snowflake runs/sf-0 runs/sf-1 runs/sf-2 --group mlp runs/mlp-0 runs/mlp-1 \
        --metric step_reward --out curves.png

Each run's `progress.csv` (written by train.py) is read; a group's curves are put on the grid of
environment steps its runs share (linear interpolation, NaN rows dropped), then averaged.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np


def read_curve(run_dir: pathlib.Path, metric: str) -> tuple[np.ndarray, np.ndarray]:
    path = pathlib.Path(run_dir) / "progress.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no progress.csv")
    return read_csv(path, metric)


def read_csv(path: pathlib.Path, metric: str) -> tuple[np.ndarray, np.ndarray]:
    """(env_steps, metric) of a progress.csv, rows where the metric is NaN dropped."""
    return curve_of(read_table(path), metric, path)


def read_table(path: pathlib.Path) -> np.ndarray:
    """A progress.csv (or its .csv.gz) as a structured array, a field per column."""
    return np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True, deletechars=""))


def curve_of(table: np.ndarray, metric: str, path: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """(env_steps, metric) of `table` (read from `path`), rows where the metric is NaN dropped."""
    if metric not in table.dtype.names:
        raise KeyError(f"{path}: no column {metric!r}; columns: {', '.join(table.dtype.names)}")
    keep = np.isfinite(table[metric])
    return table["env_steps"][keep].astype(float), table[metric][keep].astype(float)


def group_curve(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps, mean, standard error) over runs, on the steps inside every run's range."""
    lo = max(c[0][0] for c in curves)
    hi = min(c[0][-1] for c in curves)
    grid = np.unique(np.concatenate([c[0] for c in curves]))
    grid = grid[(grid >= lo) & (grid <= hi)]
    values = np.stack([np.interp(grid, steps, y) for steps, y in curves])
    se = values.std(0, ddof=1) / np.sqrt(len(curves)) if len(curves) > 1 else np.zeros(len(grid))
    return grid, values.mean(0), se


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--group",
        nargs="+",
        action="append",
        required=True,
        metavar=("NAME", "RUN"),
        help="a label followed by its run folders; repeat for each group",
    )
    p.add_argument("--metric", default="mean_return", help="a column of progress.csv")
    p.add_argument("--out", default="curves.png")
    args = p.parse_args(argv)
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, *runs in args.group:
        if not runs:
            p.error(f"group {name!r} names no run folder")
        try:
            steps, mean, se = group_curve([read_curve(pathlib.Path(r), args.metric) for r in runs])
        except (FileNotFoundError, KeyError) as err:
            print(f"error: {err.args[0]}", file=sys.stderr)
            return 1
        ax.plot(steps, mean, label=f"{name} ({len(runs)} runs)")
        ax.fill_between(steps, mean - se, mean + se, alpha=0.25)
    ax.set_xlabel("environment steps")
    ax.set_ylabel(args.metric)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
