"""Progress on the terminal, a CSV learning curve, TensorBoard events, and a plot of the curve."""

from __future__ import annotations

import csv
import pathlib
import time
import warnings

import numpy as np


class RunLogger:
    """One run folder's logs. `losses` names the learner's scalar metrics to record; `shown` those
    on the progress line; `echo` False keeps the terminal quiet (multi-seed runs
    print one line for all seeds with `line`). A resumed run keeps its CSV rows up to
    `from_update`, the update it resumed from; a CSV written with other columns (an older
    version's) is rewritten with these, a column it lacked left empty (nan)."""

    def __init__(
        self,
        run_dir: pathlib.Path,
        morphologies: list[str],
        resume: bool,
        losses: tuple[str, ...],
        shown: tuple[str, ...],
        echo: bool = True,
        from_update: int | None = None,
    ):
        self.dir = pathlib.Path(run_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.names = morphologies
        self.losses, self.shown, self.echo = tuple(losses), tuple(shown), echo
        self.csv_path = self.dir / "progress.csv"
        self.columns = ["update", "env_steps", "steps_per_s", "mean_return", "mean_length", "step_reward"]
        self.columns += [f"return/{n}" for n in morphologies] + [f"length/{n}" for n in morphologies]
        self.columns += list(self.losses)
        # episodes ended in the update, last so that older logs keep their columns' places: the
        # return of an update is a mean over these, few and short ones after fresh start states
        self.columns += ["episodes"] + [f"episodes/{n}" for n in morphologies]
        if not (resume and self.csv_path.exists()):
            with self.csv_path.open("w", newline="") as f:
                csv.writer(f).writerow(self.columns)
        else:
            with self.csv_path.open(newline="") as f:
                rows = list(csv.DictReader(f))
            if from_update is not None:  # rows logged after the restored update are redone: drop them
                rows = [r for r in rows if int(float(r["update"])) <= from_update]
            with self.csv_path.open("w", newline="") as f:
                writer = csv.DictWriter(f, self.columns, restval="nan", extrasaction="ignore")
                writer.writeheader()
                writer.writerows(rows)
        from tensorboardX import SummaryWriter  # noqa: PLC0415

        self.tb = SummaryWriter(str(self.dir / "tensorboard"))
        self.last_time = time.perf_counter()
        self.last_steps = None

    def log(self, update: int, env_steps: int, metrics: dict) -> dict:
        now = time.perf_counter()
        rate = 0.0 if self.last_steps is None else (env_steps - self.last_steps) / max(now - self.last_time, 1e-9)
        self.last_time, self.last_steps = now, env_steps
        returns = np.asarray(metrics["episode_return"])
        lengths = np.asarray(metrics["episode_length"])
        counts = np.asarray(metrics["episodes"])
        seen = counts > 0
        row = {
            "update": update,
            "env_steps": env_steps,
            "steps_per_s": rate,
            "mean_return": float(returns[seen].mean()) if seen.any() else float("nan"),
            "mean_length": float(lengths[seen].mean()) if seen.any() else float("nan"),
            "step_reward": float(np.mean(metrics["step_reward"])),
        }
        row["episodes"] = float(counts.sum())
        for name, ret, length, ok, count in zip(self.names, returns, lengths, seen, counts, strict=True):
            row[f"return/{name}"] = float(ret) if ok else float("nan")
            row[f"length/{name}"] = float(length) if ok else float("nan")
            row[f"episodes/{name}"] = float(count)
        for key in self.losses:
            row[key] = float(metrics[key])
        with self.csv_path.open("a", newline="") as f:
            csv.writer(f).writerow([row[c] for c in self.columns])
        for key, value in row.items():
            if key != "update" and np.isfinite(value):
                self.tb.add_scalar(key, value, env_steps)
        self.tb.flush()
        if self.echo:
            print(line(row, self.shown), flush=True)
        return row

    def plot(self) -> pathlib.Path:
        import matplotlib  # noqa: PLC0415

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # noqa: PLC0415

        data = np.genfromtxt(self.csv_path, delimiter=",", names=True, deletechars="")
        data = np.atleast_1d(data)
        fig, (ax, lx, bx) = plt.subplots(1, 3, figsize=(14, 4))
        for name in self.names:
            ax.plot(data["env_steps"], data[f"return/{name}"], ".-", label=name)
            lx.plot(data["env_steps"], data[f"length/{name}"], ".-", label=name)
        ax.set_ylabel("episode return")
        ax.legend(fontsize=8)
        lx.set_ylabel("episode length (control steps)")
        bx.plot(data["env_steps"], data["step_reward"])
        bx.set_ylabel("mean reward per control step")
        for axis in (ax, lx, bx):
            axis.set_xlabel("environment steps")
        fig.tight_layout()
        out = self.dir / "learning_curve.png"
        fig.savefig(out, dpi=100)
        plt.close(fig)
        return out


EPISODE_MEANS = ("episode_return", "episode_length")  # means over the episodes that ended: weighted by "episodes"


def merged(window: list[dict]) -> dict:
    """The metrics of several updates (dicts of arrays, as `update` returns them) as one row's: the
    episodes that ended summed, their mean return and length over all of them, every other metric
    the mean over the updates that have it (a TD3 update without gradient steps logs nan losses)."""
    if len(window) == 1:
        return window[0]
    counts = [np.asarray(m["episodes"], np.float64) for m in window]
    total = sum(counts)
    out = {"episodes": total}
    for key in window[0]:
        values = [np.asarray(m[key], np.float64) for m in window]
        if key in EPISODE_MEANS:
            out[key] = sum(v * c for v, c in zip(values, counts, strict=True)) / np.maximum(total, 1.0)
        elif key != "episodes":
            with warnings.catch_warnings():  # an all-nan loss (no gradient step in the window) stays nan
                warnings.simplefilter("ignore", RuntimeWarning)
                out[key] = np.nanmean(np.stack(values), axis=0)
    return out


def seed_progress(run_dir: pathlib.Path) -> list[pathlib.Path]:
    """Each lane's progress.csv as train.py writes it: RUN/seed_<n>/ for several seeds,
    RUN/<variant>/seed_<n>/ in a sweep (frozen-<groups>, topology-<name>), RUN itself for one seed."""
    several = sorted(run_dir.glob("seed_*/progress.csv")) or sorted(run_dir.glob("*-*/seed_*/progress.csv"))
    return several or [c for c in [run_dir / "progress.csv"] if c.exists()]


def update_seconds(csv_path: pathlib.Path) -> list[tuple[int, int, float]]:
    """(update, env steps, seconds) of each timed update in a progress.csv: the env steps since
    the row before over the row's rate, per update where a row covers several (--log-every). A
    row of rate 0 (the first of a process, untimed) is left out."""
    with pathlib.Path(csv_path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    timed, prev, prev_update = [], 0, 0
    for row in rows:
        update, steps, rate = int(float(row["update"])), int(float(row["env_steps"])), float(row["steps_per_s"])
        if rate > 0:
            each = max(1, update - prev_update)
            timed.append((update, (steps - prev) // each, (steps - prev) / rate / each))
        prev, prev_update = steps, update
    return timed


def _episode_stat(x: float, width: int) -> str:
    """A mean over the episodes that ended during the update: "-" where none did."""
    return f"{'-' if np.isnan(x) else f'{x:.1f}':>{width}}"


def line(row: dict, shown: tuple[str, ...], note: str = "") -> str:
    """The progress line: update, steps, steps/s, mean return and episode length, reward per step,
    the learner's shown metrics."""
    text = (
        f"update {row['update']:5d}  steps {row['env_steps']:>10,d}  {row['steps_per_s']:9.0f} steps/s  "
        f"return {_episode_stat(row['mean_return'], 9)}  length {_episode_stat(row['mean_length'], 6)}  "
        f"reward/step {row['step_reward']:7.3f}"
    )
    for key in shown:
        text += f"  {key} {row[key]:.4g}"
    return text + note
