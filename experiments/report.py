"""docs/results.md and its figures from experiments/results/, next to the thesis's numbers.

    python experiments/report.py [--results experiments/results] [--out docs/results.md]

Every number on the page is computed here from the raw files that experiments/run.py wrote
(progress CSVs per seed, eval.json, meta.json); jobs that did not reach their planned steps are
marked partial, jobs not run yet are listed as such. Hand-written commentary comes from
experiments/notes.md, included as it is.
"""

from __future__ import annotations

import argparse
import copy
import functools
import json
import pathlib
import shlex
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "experiments"))

from run import (  # noqa: E402
    CENTIPEDES,
    CPU_EXPERIMENTS,
    EXPERIMENTS,
    FROZEN,
    PORTABLE,
    PORTABLE_LEAN,
    PORTABLE_TD3,
    RESUME,
    frozen_lane,
    parked,
)

from plot import curve_of, group_curve, read_table  # noqa: E402

KINDS = {"snowflake": "Snowflake", "mlp": "MLP", "nervenet": "NerveNet"}
# Table 5.1: policy KL per update over the last 10% of 1e7 steps, centipede 6/8/12/20
THESIS_KL = {"mlp": (0.021, 0.024, 0.031, 0.044), "nervenet": (0.115, 0.137, 0.118, 0.123)}
THESIS_C20 = {"mlp": "> 3000", "nervenet": "≈ 1600 (its best clip)", "snowflake": "≈ MLP"}
THESIS_ZERO_SHOT = {  # Table 6.1 (walker rows): mean (s.e.) over 3 seeds x 100 rollouts
    "walker_3_main": {"amorpheus": "666 (134)", "smp": "176 (157)"},
    "walker_6_main": {"amorpheus": "1171 (833)", "smp": "729 (136)"},
}


def _mean_and_se(per_seed) -> tuple[float, float]:
    """The mean over seeds of per-seed values and its standard error (nan for one seed)."""
    se = float(np.std(per_seed, ddof=1) / np.sqrt(len(per_seed))) if len(per_seed) > 1 else float("nan")
    return float(np.mean(per_seed)), se


def _table(path: pathlib.Path) -> np.ndarray:
    """A progress CSV, parsed once while it is unchanged: a report asks for its curves many times."""
    stat = path.stat()
    return _parsed(path, stat.st_mtime_ns, stat.st_size)


@functools.cache
def _parsed(path: pathlib.Path, mtime_ns: int, size: int) -> np.ndarray:
    return read_table(path)


def seed_csvs(folder: pathlib.Path, pattern: str) -> list[pathlib.Path]:
    """A job's per-seed CSVs matching `pattern` (seed_*, */seed_*): run.py's gzip-compressed copies,
    or where there are none, plain ones."""
    return sorted(folder.glob(pattern + ".csv.gz")) or sorted(folder.glob(pattern + ".csv"))


def seed_number(csv: pathlib.Path) -> str:
    """n of seed_<n>.csv or seed_<n>.csv.gz."""
    return csv.name.split(".")[0].removeprefix("seed_")


class Job:
    """One job's raw results: meta.json, per-seed progress CSVs, eval.json files."""

    def __init__(self, folder: pathlib.Path):
        self.folder = folder
        self.meta = json.loads((folder / "meta.json").read_text())
        self.csvs = seed_csvs(folder, "seed_*") or seed_csvs(folder, "*-*/seed_*")

    def lanes(self) -> dict[str, Job]:
        """A sweep's variants, each as a job of its seeds (by folder: frozen-<groups>,
        topology-<name>); {} else."""
        out = {}
        for name in sorted({c.parent.name for c in self.csvs if c.parent != self.folder}):
            lane = copy.copy(self)
            lane.csvs = [c for c in self.csvs if c.parent.name == name]
            out[name] = lane
        return out

    @property
    def seeds(self) -> str:
        """How many seeds: '3', or '3 x 5 frozen sets' ('3 x 4 topologies') for a sweep."""
        lanes = self.lanes()
        if not lanes:
            return str(len(self.csvs))
        what = "frozen sets" if next(iter(lanes)).startswith("frozen-") else "topologies"
        return f"{len(self.csvs) // len(lanes)} x {len(lanes)} {what}"

    @property
    def partial(self) -> bool:
        return self.meta["status"] != "finished"

    def curves(self, metric: str):
        """(env_steps, values) per seed that logged `metric` (older runs lack policy_kl)."""
        tables = [(c, _table(c)) for c in self.csvs]
        curves = [curve_of(table, metric, c) for c, table in tables if metric in table.dtype.names]
        return [c for c in curves if len(c[0])]

    def final(self, metric: str, fraction: float = 0.1, upto: int | None = None) -> tuple[float, float, int]:
        """Mean over seeds of each seed's mean over its last `fraction` of updates (with `upto`, of
        the first `upto` env steps instead: the updates from (1 - fraction) x upto to upto); s.e.
        over seeds."""
        per_seed = []
        for steps, y in self.curves(metric):
            end = steps[-1] if upto is None else upto
            last = (steps >= end - fraction * end) & (steps <= end)
            if last.any():
                per_seed.append(float(np.mean(y[last])))
        if not per_seed:
            return float("nan"), float("nan"), 0
        return (*_mean_and_se(per_seed), len(per_seed))

    def fresh_starts(self) -> list[int]:
        """The env steps per seed at which a call went on from the job's export rather than its
        checkpoint (fresh environments; for TD3 an emptied replay buffer): call i + 1 began where
        call i ended, as `resumes[i]` of the record says."""
        calls, resumes = self.meta.get("calls", []), self.meta.get("resumes", [])
        steps = [calls[i].get("env_steps") for i, how in enumerate(resumes[: len(calls) - 1]) if how != "checkpoint"]
        return sorted({s for s in steps if s is not None})  # (a record's calls before they logged steps: none)

    def with_seeds_of(self, more: Job) -> Job:
        """This job with the seeds of `more` (the same job run again from other seeds) beside its own:
        at the steps both have reached, partial where either is."""
        merged = copy.copy(self)
        merged.csvs = [*self.csvs, *more.csvs]
        finished = not (self.partial or more.partial)
        steps = min(self.meta["env_steps"], more.meta["env_steps"])
        merged.meta = {**self.meta, "env_steps": steps, "status": "finished" if finished else "partial"}
        return merged

    def eval_partial(self, name: str) -> bool:
        """Whether eval NAME saw policies short of the planned steps (`run.py --eval` on a partial job)."""
        steps = self.meta.get("evals", {}).get(name, {}).get("env_steps")
        return self.partial if steps is None else steps < self.meta.get("end_steps", self.meta["planned_steps"])

    def eval_note(self, name: str) -> str | None:
        """'JOB: policies at N of M env steps per seed (card, date)' for a partial eval, else None."""
        ev = self.meta.get("evals", {}).get(name, {})
        if not self.eval_partial(name) or "env_steps" not in ev:
            return None
        episodes = f"{ev['episodes']} episodes per seed and robot, " if "episodes" in ev else ""
        return (
            f"{self.folder.name}: policies at {ev['env_steps']:,} of {self.meta['planned_steps']:,} env steps per "
            f"seed, {episodes}evaluated in {ev['wall_s']:.0f} s ({ev['device']}, {ev['date']})"
        )

    def eval(self, name: str) -> dict | None:
        path = self.folder / f"eval-{name}" / "eval.json"
        if not path.exists():
            return None
        return {r["morphology"]: r for r in json.loads(path.read_text())["results"]}


def load(results: pathlib.Path) -> dict[str, dict[str, Job]]:
    out = {}
    for exp in EXPERIMENTS:
        folder = results / exp
        out[exp] = {j.name: Job(folder / j.name) for j in EXPERIMENTS[exp] if (folder / j.name / "meta.json").exists()}
    return out


def _partial_evals(notes: list[str | None]) -> list[str]:
    """The line under a table that says at what steps its partial columns were evaluated."""
    notes = [x for x in notes if x]
    return ["", "*partial*: " + "; ".join(notes) + "."] if notes else []


def _fmt(mean: float, se: float, partial: bool = False) -> str:
    if not np.isfinite(mean):
        return "—"
    text = f"{mean:.0f}" if abs(mean) >= 10 else f"{mean:.3f}"
    if np.isfinite(se):
        text += f" ({se:.0f})" if abs(mean) >= 10 else f" ({se:.3f})"
    return text + (" *partial*" if partial else "")


def _eval_cell(row: dict, partial: bool) -> str:
    """An eval.py table's row as a cell: mean return (standard error over seeds), and the mean
    episode length where the table has it (eval.py's tables before lengths were added do not)."""
    text = _fmt(row["mean_return"], row["standard_error"])
    if "mean_length" in row:
        text += f", {row['mean_length']:.0f} steps"
    return text + (" *partial*" if partial else "")


def _mean_over_robots(table: dict, robots: list[str]) -> dict | None:
    """An eval.py table's rows of `robots` as one row: each seed's mean over the robots, then the
    mean and standard error over seeds (as eval.py gives them per robot). None where a robot, or
    its per-seed returns, is missing."""
    if not all(r in table and "per_run_returns" in table[r] for r in robots):
        return None
    per_seed = np.mean([[np.mean(x) for x in table[r]["per_run_returns"]] for r in robots], axis=0)
    mean, se = _mean_and_se(per_seed)
    row = {"mean_return": mean, "standard_error": se}
    if all("mean_length" in table[r] for r in robots):
        row["mean_length"] = float(np.mean([table[r]["mean_length"] for r in robots]))
    return row


def _eval_table(
    jobs: dict[str, Job],
    columns: list[str],
    name: str,
    what: str,
    rows: dict[str, list[str]],
    extra: list[str],
    mean_row: str | None = None,
) -> list[str]:
    """One eval.py table of several jobs as markdown: a row per morphology (`rows`: its cells of the
    `extra` columns, the thesis's), a column per job ("—" where a job has no such table), with
    `mean_row` a last row of the mean over those morphologies, and the line saying at what steps
    its partial columns were evaluated."""
    lines = ["| " + " | ".join([what, *columns, *extra]) + " |", "|---|" + "---|" * (len(columns) + len(extra))]
    evals = {n: jobs[n].eval(name) if n in jobs else None for n in columns}
    partial = {n: jobs[n].eval_partial(name) if n in jobs else False for n in columns}
    for robot, cells_after in rows.items():
        cells = [_eval_cell(e[robot], partial[n]) if e and robot in e else "—" for n, e in evals.items()]
        lines.append("| " + " | ".join([robot, *cells, *cells_after]) + " |")
    if mean_row:
        means = {n: _mean_over_robots(e, list(rows)) if e else None for n, e in evals.items()}
        cells = [_eval_cell(m, partial[n]) if m else "—" for n, m in means.items()]
        lines.append("| " + " | ".join([mean_row, *cells, *[""] * len(extra)]) + " |")
    return lines + _partial_evals([jobs[n].eval_note(name) for n in columns if n in jobs and evals[n]])


def moving_mean(y: np.ndarray, fraction: float) -> np.ndarray:
    """Each value's mean with the ones before it, over a window of `fraction` of the values (at least
    one; fewer at the start)."""
    window = max(1, round(fraction * len(y)))
    total = np.cumsum(np.concatenate([[0.0], y]))
    ends = np.arange(1, len(y) + 1)
    starts = np.maximum(0, ends - window)
    return (total[ends] - total[starts]) / (ends - starts)


def _axes():
    """A new figure and its axes, in the size every plot of the page takes, drawn off-screen."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    return plt.subplots(figsize=(5, 3.4))


def _save(fig, ax, title: str, xlabel: str, ylabel: str, path: pathlib.Path):
    """Labels, grid and legend on `ax`, then `fig` written to `path` and closed."""
    import matplotlib.pyplot as plt  # noqa: PLC0415
    from matplotlib.ticker import EngFormatter  # noqa: PLC0415

    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if xlabel == "environment steps":
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))  # 200k, 1M: six-digit ticks run together
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _plot_curves(groups: dict[str, Job], metric: str, title: str, path: pathlib.Path, ylabel: str, smooth: float = 0.0):
    """Mean over seeds (band: standard error) of `metric` per job; with `smooth`, each seed's curve
    is first a moving mean over that fraction of its updates (the title says so). A dotted line in
    the job's colour marks each step where it went on from its export (`Job.fresh_starts`)."""
    fig, ax = _axes()
    if smooth:
        title += f"\n(moving mean over {smooth:.0%} of the updates)"
    marked = False
    for label, job in groups.items():
        curves = [(x, moving_mean(y, smooth)) for x, y in job.curves(metric)] if smooth else job.curves(metric)
        if not curves:
            continue
        steps, mean, se = group_curve(curves)
        line = ax.plot(steps, mean, label=label + (" (partial)" if job.partial else ""))[0]
        ax.fill_between(steps, mean - se, mean + se, color=line.get_color(), alpha=0.2)
        for step in job.fresh_starts():
            note = None if marked else "went on from an export: fresh environments (TD3: buffer emptied)"
            ax.axvline(step, color=line.get_color(), linestyle=":", linewidth=1, alpha=0.7, label=note)
            marked = True
    _save(fig, ax, title, "environment steps", ylabel, path)


def _plot_transfer(evals: dict[str, dict], partial: dict[str, bool], path: pathlib.Path):
    """Figure 5.8: zero-shot return (error bar: standard error over seeds) against the size of the
    robot evaluated, one line per policy; rows named `NAME_<size>` in each eval.py table."""
    fig, ax = _axes()
    for label, rows in evals.items():
        sized = sorted((int(name.rsplit("_", 1)[1]), row) for name, row in rows.items())
        sizes = [n for n, _ in sized]
        means = [row["mean_return"] for _, row in sized]
        errors = [row["standard_error"] for _, row in sized]
        ax.errorbar(
            sizes, means, yerr=errors, marker="o", capsize=3, label=label + (" (partial)" if partial[label] else "")
        )
    _save(
        fig, ax, "trained on centipede_20, zero-shot (figure 5.8)", "centipede size evaluated", "episode return", path
    )


_CONTINUED = {  # how a resume continued (run.py's record) -> what the status table says
    "checkpoint": "from its checkpoint",
    PORTABLE: "from its export, fresh environments",
    PORTABLE_TD3: "from its export, fresh environments, replay buffer emptied",
    PORTABLE_LEAN: "from its parameters (fresh optimiser and targets), fresh environments, replay buffer emptied",
}


def _continued(resumes: list[str]) -> str:
    """How a job went on over its calls, e.g. '2x from its checkpoint; 1x from its export, ...'."""
    counts = {kind: resumes.count(kind) for kind in dict.fromkeys(resumes)}
    return "; ".join(f"{n}x {_CONTINUED.get(kind, kind)}" for kind, n in counts.items()) or "one call"


def _status_table(jobs: dict[str, dict[str, Job]]) -> list[str]:
    rows = [
        "| experiment / job | status | env steps per seed | seeds | train wall time | calls | continued | card "
        "| date |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    held = parked()
    for exp, defined in EXPERIMENTS.items():
        for d in defined:
            job = jobs[exp].get(d.name)
            if job is None:
                rows.append(f"| {exp}/{d.name} | not run yet | — | — | — | — | — | — | — |")
                continue
            m = job.meta
            calls = m.get("calls", [])
            continued = _continued(m.get("resumes", []))
            if (where := held.get(f"full/{exp}/{d.name}")) and m["status"] == "partial":
                continued += f"; parked (not carried; its run folder is in {RESUME} at {where['commit'][:7]})"
            rows.append(
                f"| {exp}/{d.name} | {m['status']} | {m['env_steps']:,} of {m['planned_steps']:,} | {job.seeds} | "
                f"{m['train_wall_s']:.0f} s | {len(calls) or '—'} | {continued} | {m['device']} | {m['date']} |"
            )
    return rows


def chapter5(jobs: dict[str, Job], figures: pathlib.Path, rel: str) -> list[str]:
    lines = ["## Chapter 5: Snowflake", ""]
    if not jobs:
        lines += ["No chapter 5 job has run yet; the thesis's numbers stand in their columns.", ""]
    lines += [
        "Final return: each seed's mean episode return over the last 10% of its updates, mean over seeds",
        "(standard error over seeds). KL: the KL from the policy that collected an update's batch to the",
        "policy after the update, over that batch (`policy_kl`), same window (thesis Table 5.1).",
        "",
        "| centipede | "
        + " | ".join(f"{v} return" for v in KINDS.values())
        + " | "
        + " | ".join(f"{v} KL" for v in KINDS.values())
        + " | thesis KL MLP / GNN |",
        "|---|" + "---|" * (2 * len(KINDS) + 1),
    ]
    for i, n in enumerate(CENTIPEDES):
        ret, kl = [], []
        for kind in KINDS:
            job = jobs.get(f"{kind}-c{n}")
            ret.append(_fmt(*job.final("mean_return")[:2], job.partial) if job else "—")
            kl.append(_fmt(*job.final("policy_kl")[:2], job.partial) if job else "—")
        thesis = f"{THESIS_KL['mlp'][i]} / {THESIS_KL['nervenet'][i]}"
        lines.append(f"| {n} | " + " | ".join(ret) + " | " + " | ".join(kl) + f" | {thesis} |")
    lines += [
        "",
        "Thesis, centipede_20 after 1e7 steps: " + "; ".join(f"{KINDS[k]} {v}" for k, v in THESIS_C20.items()) + ".",
        "",
    ]
    for n in CENTIPEDES:
        groups = {KINDS[k]: jobs[f"{k}-c{n}"] for k in KINDS if f"{k}-c{n}" in jobs}
        if groups:
            _plot_curves(
                groups, "mean_return", f"centipede_{n} (figure 5.7)", figures / f"fig5_7_c{n}.png", "episode return"
            )
            lines.append(f"![centipede_{n}]({rel}/fig5_7_c{n}.png)")
    c20 = {KINDS[k]: jobs[f"{k}-c20"] for k in ("snowflake", "nervenet") if f"{k}-c20" in jobs}
    if c20:
        _plot_curves(
            c20, "policy_kl", "policy KL per update, centipede_20 (fig. 5.11)", figures / "fig5_11_kl.png", "KL"
        )
        _plot_curves(
            c20,
            "clip_fraction",
            "clipped fraction, centipede_20 (fig. 5.11)",
            figures / "fig5_11_clip.png",
            "fraction clipped",
        )
        lines += ["", f"![KL]({rel}/fig5_11_kl.png) ![clipped]({rel}/fig5_11_clip.png)"]
    if lines[-1]:  # a figure line ends the section above; without figures it already ends blank
        lines.append("")
    lines += ["### Zero-shot transfer of the centipede_20 policies (figure 5.8)", ""]
    evals = {k: jobs[f"{k}-c20"].eval("transfer") for k in KINDS if f"{k}-c20" in jobs}
    evals = {k: v for k, v in evals.items() if v}
    if evals:
        names = list(next(iter(evals.values())))
        lines += ["| evaluated on | " + " | ".join(KINDS[k] for k in evals) + " |", "|---|" + "---|" * len(evals)]
        for name in names:
            lines.append(
                f"| {name} | "
                + " | ".join(_eval_cell(e[name], jobs[f"{k}-c20"].eval_partial("transfer")) for k, e in evals.items())
                + " |"
            )
        lines += _partial_evals([jobs[f"{k}-c20"].eval_note("transfer") for k in evals])
        _plot_transfer(
            {KINDS[k]: e for k, e in evals.items()},
            {KINDS[k]: jobs[f"{k}-c20"].eval_partial("transfer") for k in evals},
            figures / "fig5_8_transfer.png",
        )
        lines += ["", f"![transfer]({rel}/fig5_8_transfer.png)"]
    else:
        lines.append("Not run yet (runs after the centipede_20 jobs finish).")
    return lines + [""]


PER_TYPE = "ch5-node-type"  # ch5-scaling's jobs with the observation statistics per node type
PER_TYPE_CLAIM = ", per-type statistics"  # a chapter 5 claim's name, judged on those jobs


def node_type(pooled: dict[str, Job], typed: dict[str, Job], figures: pathlib.Path, rel: str) -> list[str]:
    """Figure 5.7's jobs again with the observation statistics per node type (ch5-node-type) beside
    the pooled ones (ch5-scaling), each pair at the env steps both have reached."""
    lines = [
        "### Figure 5.7 with the observation statistics per node type",
        "",
        "ch5-scaling's jobs scale every node's features by statistics pooled over all nodes, so on",
        "centipede_n the root's height, orientation and velocities reach the policy scaled by the joints'",
        "spread (experiments/notes.md); ch5-node-type runs the same jobs with statistics per node type",
        "(`--ppo.obs_norm node_type`, the default since 2026-12-25). Each pair over the last 10% of the",
        "env steps both have reached (mean over seeds, s.e.).",
        "",
    ]
    if not typed:
        return lines + ["Not run yet.", ""]
    lines += [
        "| job | steps per seed | return, pooled | return, per type | `policy_kl`, pooled | `policy_kl`, per type |",
        "|---|---|---|---|---|---|",
    ]
    for name, job in typed.items():
        other = pooled.get(name)
        upto = min(job.meta["env_steps"], other.meta["env_steps"]) if other else job.meta["env_steps"]
        cells = []
        for metric in ("mean_return", "policy_kl"):
            for side in (other, job):
                cells.append(_fmt(*side.final(metric, 0.1, upto)[:2]) if side else "—")
        mark = " *partial*" if job.partial or (other and other.partial) else ""
        lines.append(f"| {name} | {upto:,}{mark} | " + " | ".join(cells) + " |")
    lines.append("")
    for n in CENTIPEDES:
        groups = {}
        for kind, label in KINDS.items():
            name = f"{kind}-c{n}"
            # a figure once a per-type job has logged an update (a first call may end in its start-up)
            if name in typed and typed[name].meta["env_steps"] > 0:
                if name in pooled:
                    groups[f"{label}, pooled"] = pooled[name]
                groups[f"{label}, per type"] = typed[name]
        if groups:
            path = figures / f"fig5_7_node_type_c{n}.png"
            title = f"centipede_{n}, pooled and per-type statistics"
            _plot_curves(groups, "mean_return", title, path, "episode return")
            lines.append(f"![centipede_{n}, per type]({rel}/{path.name})")
    return lines + [""]


def _frozen_ordering(sets: dict[str, Job]) -> list[str]:
    """Figure 5.6's claim beside the order the sets' final returns are in here."""
    finals = {name: job.final("mean_return")[0] for name, job in sets.items()}
    ranked = sorted((n for n in finals if np.isfinite(finals[n])), key=lambda n: -finals[n])
    thesis = (
        "Thesis (figure 5.6, centipede_6 after 1e7 steps): training only the updater, Snowflake's set, is "
        "the most effective, and every set beats training the whole GNN."
    )
    if len(ranked) < 2:
        return [thesis]
    job = next(iter(sets.values()))
    when = f"at {job.meta['env_steps']:,} of {job.meta['planned_steps']:,} env steps per seed" + (
        " (*partial*)" if job.partial else ""
    )
    agree = []
    if "train-updater" in ranked:
        agree.append(f"train-updater ranks {ranked.index('train-updater') + 1} of {len(ranked)}")
    if "train-all" in ranked:
        lowest = ranked[-1] == "train-all"
        agree.append("train-all is the lowest" if lowest else f"train-all ranks {ranked.index('train-all') + 1}")
    return [thesis, f"Here, {when}, best to worst: {' > '.join(ranked)}; {', '.join(agree)}."]


def frozen(jobs: dict[str, Job], figures: pathlib.Path, rel: str) -> list[str]:
    """Figure 5.6 from the sweep job's lanes, named by the group each trains (train-updater, ...)."""
    lines = ["### Frozen-set ablation on centipede_6 (figure 5.6)", ""]
    lanes = next(iter(jobs.values())).lanes() if jobs else {}
    sets = {name: lanes[frozen_lane(groups)] for name, groups in FROZEN.items() if frozen_lane(groups) in lanes}
    if not sets:
        return lines + ["Not run yet.", ""]
    lines += ["| trained group (the rest frozen) | final return |", "|---|---|"]
    for name, job in sets.items():
        lines.append(f"| {name} | {_fmt(*job.final('mean_return')[:2], job.partial)} |")
    lines += ["", *_frozen_ordering(sets)]
    _plot_curves(
        sets,
        "mean_return",
        "centipede_6, frozen sets (fig. 5.6)",
        figures / "fig5_6.png",
        "episode return",
        SMOOTH,
    )
    return lines + ["", f"![frozen sets]({rel}/fig5_6.png)", ""]


def topology_runs(walker: dict[str, Job], topology: dict[str, Job]) -> dict[str, Job]:
    """Figure 6.1's runs by policy and graph (smp-star, nervenet-full, ...): SMP on the morphology is
    ch6-walker's SMP job, its star and line are jobs of their own, and NerveNet's four graphs are
    the lanes of two sweep jobs (nervenet-morphology-star, nervenet-line-full)."""
    runs = {"smp-morphology": walker["smp"]} if "smp" in walker else {}
    for name, job in topology.items():
        lanes = job.lanes()
        if not lanes:
            runs[name] = job
        kind = name.split("-")[0]
        runs.update({f"{kind}-{lane.removeprefix('topology-')}": part for lane, part in lanes.items()})
    return runs


def chapter6(walker: dict[str, Job], topology: dict[str, Job], figures: pathlib.Path, rel: str) -> list[str]:
    lines = ["## Chapter 6: Amorpheus", ""]
    if walker:
        header = "| walker++ train (TD3) | training return over the 4 robots, last 10% of the steps |"
        # a partial job beside a further one: both again over the steps the shorter has reached
        common = min(job.meta["env_steps"] for job in walker.values())
        compare = len(walker) > 1 and any(job.meta["env_steps"] > common for job in walker.values())
        if compare:
            header += f" the same, last 10% of the first {common:,} steps per seed |"
        lines += [header, "|---|---|" + ("---|" if compare else "")]
        for name, job in walker.items():
            row = f"| {name} | {_fmt(*job.final('mean_return')[:2], job.partial)} |"
            if compare:
                row += f" {_fmt(*job.final('mean_return', upto=common)[:2])} |"
            lines.append(row)
        _plot_curves(
            walker, "mean_return", "walker++ (figure 6.4)", figures / "fig6_4_walker.png", "mean episode return"
        )
        lines += ["", f"![walker++]({rel}/fig6_4_walker.png)", ""]
    else:
        lines += ["walker++ (figure 6.4): not run yet.", ""]
    columns = list(walker) or [job.name for job in EXPERIMENTS["ch6-walker"]]  # before any has run
    lines += ["Zero-shot on the walker++ test robots (Table 6.1):", ""]
    thesis = {robot: [t["amorpheus"], t["smp"]] for robot, t in THESIS_ZERO_SHOT.items()}
    lines += _eval_table(walker, columns, "zero-shot", "test robot", thesis, ["thesis Amorpheus", "thesis SMP"])
    trained = [r["morphology"] for job in walker.values() for r in (job.eval("train-robots") or {}).values()]
    if trained:
        lines += [
            "",
            "The same policies on the robots they trained on, deterministic (eval.py; the curve above is",
            "the training episodes', with exploration noise and, after a call's fresh start states, cut short):",
            "",
        ]
        robots = dict.fromkeys(trained, [])
        lines += _eval_table(walker, columns, "train-robots", "training robot", robots, [], "mean of the robots")
    lines += ["", "### Topology ablation (figure 6.1)", ""]
    graphs = topology_runs(walker, topology)
    if graphs:
        lines += ["| policy and graph | final return |", "|---|---|"]
        for name, job in graphs.items():
            lines.append(f"| {name} | {_fmt(*job.final('mean_return')[:2], job.partial)} |")
        for kind in ("smp", "nervenet"):
            groups = {n.removeprefix(kind + "-"): j for n, j in graphs.items() if n.startswith(kind + "-")}
            if groups:
                _plot_curves(
                    groups,
                    "mean_return",
                    f"{kind}, walker++ topologies (fig. 6.1)",
                    figures / f"fig6_1_{kind}.png",
                    "mean episode return",
                )
                lines += ["", f"![{kind}]({rel}/fig6_1_{kind}.png)"]
    else:
        lines.append("Not run yet.")
    return lines + [""]


def _value_at(job: Job, metric: str, steps: int) -> float:
    """Mean over seeds of `metric` at the last update at or before `steps` env steps."""
    values = []
    for x, y in job.curves(metric):
        upto = np.flatnonzero(x <= steps)
        if len(upto):
            values.append(float(y[upto[-1]]))
    return float(np.mean(values)) if values else float("nan")


COMPARED_METRICS = {  # progress.csv column: (row label, format)
    "mean_return": ("episode return", "{:.1f}"),
    "mean_length": ("episode length (control steps)", "{:.1f}"),
    "step_reward": ("reward per step", "{:.3f}"),
    "entropy": ("policy entropy (nats; {initial:.1f} at the initial log-std 0)", "{:.1f}"),
    "policy_kl": ("policy KL per update, before to after (Table 5.1)", "{:.4f}"),
    "approx_kl": ("approx. KL per minibatch step, mean over the update", "{:.4f}"),
    "clip_fraction": ("clipped fraction", "{:.3f}"),
}
WINDOW = 0.1  # the window rows: each seed's mean over its updates in the last 10% of the common steps
WINDOWED_METRICS = ("mean_return", "policy_kl", "clip_fraction")
SMOOTH = 0.05  # the compared tables' figures: moving mean over 5% of each run's updates


def _cell(fmt: str, mean: float, se: float) -> str:
    """A compared table's cell: the mean in `fmt`, its standard error in brackets where there is one."""
    if not np.isfinite(mean):
        return "—"
    return fmt.format(mean) + (f" ({fmt.format(se)})" if np.isfinite(se) else "")


def _compared(
    jobs: dict[str, Job], rows: list[str], actions: int, name: str, morphology: str, figures: pathlib.Path, rel: str
) -> list[str]:
    """One table of jobs side by side: `rows` (the settings), then COMPARED_METRICS at the env steps
    every job has reached (mean over seeds) and WINDOWED_METRICS over the last WINDOW of those steps
    (with the standard error over seeds where a job has several), then each job's status; and the
    curves of return, reward per step, length and entropy as figures NAME_return.png, ... (moving
    means, SMOOTH). A Gaussian policy over `actions` actions has entropy
    actions * (1 + log 2 pi) / 2 at log-std 0."""
    common = min(j.meta["env_steps"] for j in jobs.values())
    initial = actions * 0.5 * (1 + np.log(2 * np.pi))
    several = " and, in brackets, the standard error over seeds" if any(len(j.csvs) > 1 for j in jobs.values()) else ""
    lines = [f"All at {common:,} env steps per seed (mean over seeds{several}).", ""]
    lines += ["| | " + " | ".join(jobs) + " |", "|---|" + "---|" * len(jobs), *rows]
    shown = [(m, 0.0, label.format(initial=initial), fmt) for m, (label, fmt) in COMPARED_METRICS.items()]
    for metric in WINDOWED_METRICS:
        label, fmt = COMPARED_METRICS[metric]
        shown.append((metric, WINDOW, f"{label.split(' (')[0]}, mean of the last {WINDOW:.0%} of the steps", fmt))
    for metric, window, label, fmt in shown:
        if window:  # (mean, s.e.) over seeds of each seed's window mean; s.e. NaN for one seed
            values = [j.final(metric, window, common)[:2] for j in jobs.values()]
        else:
            values = [(_value_at(j, metric, common), np.nan) for j in jobs.values()]
        if not np.isfinite([v for v, _ in values]).any():
            continue  # a metric none of these runs logged
        cells = " | ".join(_cell(fmt, v, se) for v, se in values)
        lines.append(f"| {label} | {cells} |")
    lines.append(
        "| status | " + " | ".join(f"{j.meta['status']}, {j.meta['env_steps']:,} steps" for j in jobs.values()) + " |"
    )
    plotted = {"mean_return": "return", "step_reward": "reward", "mean_length": "length", "entropy": "entropy"}
    plotted = {m: short for m, short in plotted.items() if any(j.curves(m) for j in jobs.values())}  # TD3: no entropy
    for metric, short in plotted.items():
        label = COMPARED_METRICS[metric][0].split(" (")[0]
        _plot_curves(jobs, metric, f"{morphology}, {label}", figures / f"{name}_{short}.png", short, SMOOTH)
    if plotted:
        lines += ["", " ".join(f"![{n}]({rel}/{name}_{n}.png)" for n in plotted.values())]
    return lines + [""]


def minibatch(jobs_by_exp: dict[str, dict[str, Job]], figures: pathlib.Path, rel: str) -> list[str]:
    """The Snowflake centipede_20 job at three batch settings (ch5-minibatch, ch5-batch and the
    thesis's in ch5-scaling), compared at the env steps all that have run have reached."""
    lines = ["### Batch and minibatch size: updates and Adam steps (Snowflake, centipede_20)", ""]
    compared = {  # label: (job, steps per seed and update, minibatch size)
        "32,768 per update, minibatch 2,048": (jobs_by_exp["ch5-minibatch"].get("snowflake-c20-mb2048"), 32_768, 2048),
        "32,768 per update, minibatch 256": (jobs_by_exp["ch5-batch"].get("snowflake-c20-b32768"), 32_768, 256),
        "2,048 per update, minibatch 256": (jobs_by_exp["ch5-scaling"].get("snowflake-c20"), 2048, 256),
    }
    jobs = {label: job for label, (job, _, _) in compared.items() if job is not None}
    if not jobs:
        return lines + ["Not run yet.", ""]
    updates = {label: 10_000_000 // compared[label][1] for label in jobs}
    adam = {label: updates[label] * 10 * (compared[label][1] // compared[label][2]) for label in jobs}  # 10 epochs
    lines += [
        "10 epochs per update. The thesis's 2,048-step batches in minibatches of 256 took 4,883 updates and",
        "about 390,000 Adam steps in 1e7 steps.",
        "",
    ]
    rows = [
        "| updates in 1e7 env steps | " + " | ".join(f"{updates[k]:,}" for k in jobs) + " |",
        "| Adam steps in 1e7 env steps | " + " | ".join(f"{adam[k]:,}" for k in jobs) + " |",
    ]
    return lines + _compared(jobs, rows, 58, "minibatch", "centipede_20", figures, rel)


CPU_BATCH = "cpu-batch-c6"  # results/CPU_BATCH/JOB: train.py runs on the development CPU, one seed each
CPU_BATCH_SEEDS = "cpu-batch-c6-seeds"  # run.py's seeds 1 and 2 of the jobs at 512 steps per update, shown with them
CPU_BATCH_JOBS = (  # the columns' order
    "mlp-c6-b2048",
    "mlp-c6-b32768",
    "mlp-c6-b2048-e256",
    "snowflake-c6-b2048",
    "nervenet-c6-b2048",
    "mlp-c6-b512",
    "snowflake-c6-b512",
    "nervenet-c6-b512",
)


def cpu_setting(command: str) -> tuple[str, int]:
    """A CPU run's column label (policy, environments x rollout) and steps per update, as its
    train.py command sets them."""
    args = shlex.split(command)

    def value(flag: str) -> str:
        if flag not in args[:-1]:
            raise ValueError(f"the CPU run's command sets no {flag}: {command}")
        return args[args.index(flag) + 1]

    kind = value("--preset").split("-")[0]
    envs, rollout = int(value("--ppo.num_envs")), int(value("--ppo.rollout"))
    return f"{KINDS.get(kind, kind)}, {envs:,} envs x {rollout} steps", envs * rollout


def _planned_row(jobs: dict[str, Job], label: str = "planned steps (learning rate 0 there)") -> str:
    return f"| {label} | " + " | ".join(f"{j.meta['planned_steps']:,}" for j in jobs.values()) + " |"


def _seeds_row(jobs: dict[str, Job]) -> str:
    return "| seeds | " + " | ".join(str(len(j.csvs)) for j in jobs.values()) + " |"


def cpu_batch(results: pathlib.Path, figures: pathlib.Path, rel: str) -> list[str]:
    """The batch question of the section above on centipede_6, where a 2-core CPU can run it: the
    thesis's 2,048 steps per update against the GPU jobs' 32,768, the three policies at 2,048, and
    the three policies at 512, appendix A.2's batch for Snowflake at this size (one seed per setting,
    with the seeds 1 and 2 of `run.py cpu-batch-c6-seeds` once they reach its steps)."""
    by_name, running = seeded_cpu_jobs(results, CPU_BATCH, CPU_BATCH_JOBS, CPU_BATCH_SEEDS)
    settings = {j: cpu_setting(j.meta["command"]) for j in by_name.values()}
    jobs = {label: j for j, (label, _) in settings.items()}
    if not jobs:
        return []
    lines = [
        "### Steps per update and policies on centipede_6 (2-core CPU)",
        "",
        "The same question on a robot small enough for the development CPU, run with train.py (commands",
        "below; minibatches of 256, of 64 at 512 steps per update; 10 epochs; the learning rate decays linearly",
        "to 0 at the planned steps). One seed per setting; seeds 1 and 2 of a job at 512 steps per update,",
        "where `experiments/run.py cpu-batch-c6-seeds` has trained them as far as its seed 0, are shown with it.",
        "",
    ]
    rows = [
        "| steps per update | " + " | ".join(f"{steps:,}" for _, steps in settings.values()) + " |",
        _planned_row(jobs),
        _seeds_row(jobs),
    ]
    return lines + _compared(jobs, rows, 16, "cpu_batch_c6", "centipede_6", figures, rel) + _pending(running)


def cpu_jobs(results: pathlib.Path, experiment: str = CPU_BATCH, names=CPU_BATCH_JOBS) -> list[Job]:
    """The CPU runs of `experiment` that have results, in the order of `names`."""
    folder = results / experiment
    return [Job(folder / name) for name in names if (folder / name / "meta.json").exists()]


CPU_FROZEN = "cpu-frozen-c6"  # results/CPU_FROZEN/JOB: figure 5.6's jobs with train.py on the development CPU
CPU_FROZEN_JOBS = tuple(FROZEN)  # train-all, train-encoder, ...: run.py FROZEN_JOBS, one seed each


def frozen_groups(command: str) -> str:
    """The groups a frozen-set run's command freezes, as the table shows them ('none' for '')."""
    args = shlex.split(command)
    if "--policy.frozen" not in args[:-1]:
        raise ValueError(f"the frozen-set run's command sets no --policy.frozen: {command}")
    return args[args.index("--policy.frozen") + 1].replace(",", ", ") or "none"


CPU_FROZEN_SEEDS = "cpu-frozen-c6-seeds"  # run.py's seeds 1 and 2 of those jobs, shown with them


def with_later_seeds(jobs: dict[str, Job], results: pathlib.Path, *experiments: str) -> dict[str, str]:
    """Adds to each of `jobs` (by name) the seeds that run.py's `experiments`, in turn, trained again
    from later seeds, once they have reached the job's steps (so that seeds still running do not pull
    a whole table back to their steps). Returns, for the others, how far they are: job name ->
    'seeds 1 and 2 of JOB at N of M' (joined by '; ' where several experiments have such seeds)."""
    running = {}
    for experiment in experiments:
        for more in cpu_jobs(results, experiment, tuple(jobs)):
            name = more.folder.name
            if more.meta["env_steps"] >= jobs[name].meta["env_steps"]:
                jobs[name] = jobs[name].with_seeds_of(more)
                continue
            seeds = " and ".join(seed_number(c) for c in more.csvs)
            label = "seeds" if len(more.csvs) > 1 else "seed"
            text = f"{label} {seeds} of {name} at {more.meta['env_steps']:,} of {more.meta['planned_steps']:,}"
            running[name] = f"{running[name]}; {text}" if name in running else text
    return running


def seeded_cpu_jobs(
    results: pathlib.Path, experiment: str, names, *later: str
) -> tuple[dict[str, Job], dict[str, str]]:
    """The CPU runs of `experiment` by job name, in the order of `names`, each with the seeds that
    the experiments `later` trained again once they have reached its steps; and, for the others,
    how far those seeds are (with_later_seeds). No later seeds where `later` is empty."""
    jobs = {j.folder.name: j for j in cpu_jobs(results, experiment, names)}
    return jobs, with_later_seeds(jobs, results, *later)


def _pending(running: dict[str, str], prefix: str = "") -> list[str]:
    """The line under a table that lists the later seeds not yet in it (of the jobs named `prefix`...)."""
    if pending := [text for name, text in running.items() if name.startswith(prefix)]:
        return ["*partial*, not yet in the table: " + "; ".join(pending) + " env steps.", ""]
    return []


def cpu_frozen(results: pathlib.Path, figures: pathlib.Path, rel: str) -> list[str]:
    """Figure 5.6 where the 2-core CPU can run it: run.py's ch5-frozen jobs (Snowflake on
    centipede_6, 256 steps per update), seed 0 from train.py and seeds 1 and 2 from
    `run.py cpu-frozen-c6-seeds`, compared at their common steps."""
    jobs, running = seeded_cpu_jobs(results, CPU_FROZEN, CPU_FROZEN_JOBS, CPU_FROZEN_SEEDS)
    if not jobs:
        return []
    lines = [
        "### Frozen-set ablation on centipede_6 (2-core CPU)",
        "",
        "Figure 5.6's five frozen sets, each as a job of its own (the GPU job `ch5-frozen` trains them side",
        "by side in one jit), seed 0 with train.py (commands below): Snowflake, 32 environments x 8 steps",
        "per update in minibatches of 32, 10 epochs, the learning rate decaying linearly to 0 at the planned",
        "steps. Thesis: training only the updater is best, and every single group beats training the whole",
        "GNN. Seeds 1 and 2 of a job, where `experiments/run.py cpu-frozen-c6-seeds` has trained them as",
        "far as its seed 0, are shown with it.",
        "",
    ]
    rows = [
        "| frozen (initial values kept) | "
        + " | ".join(frozen_groups(j.meta["command"]) for j in jobs.values())
        + " |",
        _planned_row(jobs),
        _seeds_row(jobs),
    ]
    return lines + _compared(jobs, rows, 16, "cpu_frozen_c6", "centipede_6", figures, rel) + _pending(running)


CPU_TOPOLOGY = "cpu-topology-walker"  # results/CPU_TOPOLOGY/JOB: run.py's CPU-sized copies of figure 6.1's jobs
CPU_TOPOLOGY_JOBS = tuple(job.name for job in CPU_EXPERIMENTS[CPU_TOPOLOGY])
CPU_TOPOLOGY_SEEDS = "cpu-topology-walker-seeds"  # more seeds of those jobs, shown with them


def cpu_topology(results: pathlib.Path, figures: pathlib.Path, rel: str) -> list[str]:
    """Figure 6.1 where the 2-core CPU can run it: `run.py cpu-topology-walker`, SMP and NerveNet
    under each graph, compared at their common steps (SMP and NerveNet apart); a job of
    `run.py cpu-topology-walker-seeds` adds its seeds to the job of the same name once they have
    reached its steps (until then a line under the table says how far they are, so that seeds still
    running do not pull the whole table back to their steps)."""
    jobs, running = seeded_cpu_jobs(results, CPU_TOPOLOGY, CPU_TOPOLOGY_JOBS, CPU_TOPOLOGY_SEEDS)
    if not jobs:
        return []
    lines = [
        "### Topology ablation on walker_7_main (2-core CPU)",
        "",
        "Figure 6.1's jobs as `experiments/run.py --list cpu-topology-walker` prints them (commands below):",
        "TD3 on walker_7_main alone, 8 environments, one gradient step per 4 environment steps (the thesis:",
        "one per step), the thesis's 10,000 random warm-up steps, batch 100. Thesis: for SMP, star performs",
        "on par with morphology and line worse; for NerveNet, all graphs about the same (star marginally",
        "better), the fully connected one slower at the start. Seeds 1 and 2 of a job, where",
        "`experiments/run.py cpu-topology-walker-seeds` has trained them as far as its seed 0, are shown",
        "with it.",
        "",
    ]
    for kind, label in (("smp", "SMP"), ("nervenet", "NerveNet")):
        group = {n.removeprefix(f"{kind}-"): j for n, j in jobs.items() if n.startswith(f"{kind}-")}
        if group:
            lines += [f"{label}:", ""]
            lines += _compared(
                group,
                [_planned_row(group, "planned steps"), _seeds_row(group)],
                0,
                f"cpu_topology_{kind}",
                f"walker_7_main, {label}",
                figures,
                rel,
            )
            lines += _pending(running, f"{kind}-")
    return lines


CPU_WALKER = "cpu-walker-amorpheus"  # results/CPU_WALKER/amorpheus: Amorpheus at cpu-topology-walker's size
CPU_WALKER_JOBS = tuple(job.name for job in CPU_EXPERIMENTS[CPU_WALKER])


def cpu_walker(results: pathlib.Path, figures: pathlib.Path, rel: str) -> list[str]:
    """Figure 6.4's comparison where the 2-core CPU can run it: `run.py cpu-walker-amorpheus`
    (Amorpheus, three seeds) beside cpu-topology-walker's smp-morphology job (SMP on the walker's
    own graph, with its later seeds), at the env steps both have reached."""
    amorpheus = cpu_jobs(results, CPU_WALKER, CPU_WALKER_JOBS)
    smp, running = seeded_cpu_jobs(results, CPU_TOPOLOGY, ("smp-morphology",), CPU_TOPOLOGY_SEEDS)
    if not (amorpheus and smp):
        return []
    jobs = {"Amorpheus": amorpheus[0], "SMP": smp["smp-morphology"]}
    text = [
        "Figure 6.4's question at the size of the topology runs above: TD3 on walker_7_main alone, 8",
        "environments, one gradient step per 4 environment steps, the thesis's warm-up and batch; Amorpheus",
        "(`experiments/run.py cpu-walker-amorpheus`) beside the SMP job of the table above (its morphology",
        "graph). The thesis trains both on all of walker++ at once, where Amorpheus beats SMP; one walker",
        "tests only how well each learns a single body, not the multi-morphology setting itself.",
    ]
    heading = "Amorpheus and SMP on walker_7_main (2-core CPU)"
    return _pair_section(heading, text, jobs, (0, "cpu_walker", "walker_7_main", figures, rel), running)


def _pair_section(heading: str, text: list[str], jobs: dict[str, Job], compared: tuple, running: dict) -> list[str]:
    """A CPU section of two jobs side by side: its heading and text, then `_compared(jobs, rows,
    *compared)` with the planned steps and seeds as its rows, then the later seeds still running."""
    rows = [_planned_row(jobs, "planned steps"), _seeds_row(jobs)]
    return [f"### {heading}", "", *text, "", *_compared(jobs, rows, *compared), *_pending(running)]


# results/CPU_OBSNORM/JOB: cpu-batch-c6 jobs at 512 steps per update with the statistics per node type
CPU_OBSNORM = "cpu-obsnorm-c6"
CPU_OBSNORM_JOBS = tuple(job.name for job in CPU_EXPERIMENTS[CPU_OBSNORM])
CPU_OBSNORM_SEEDS = "cpu-obsnorm-c6-seeds"  # run.py's later seeds of its one-seed jobs, shown with them
CPU_OBSNORM_SEED_2 = "cpu-obsnorm-c6-seed-2"  # and the seed after those
CPU_OBSNORM_LATER = (CPU_OBSNORM_SEEDS, CPU_OBSNORM_SEED_2)
# job name -> [(seed, the experiment that trains it)], in seed order
LATER_SEEDED = {
    name: [(job.first_seed, e) for e in CPU_OBSNORM_LATER for job in CPU_EXPERIMENTS[e] if job.name == name]
    for name in CPU_OBSNORM_JOBS
}


def cpu_obsnorm(results: pathlib.Path, figures: pathlib.Path, rel: str) -> list[str]:
    """The observation normaliser's grouping on centipede_6, per policy: cpu-batch-c6's job at 512
    steps per update (statistics pooled over every node, with its later seeds) beside
    `run.py cpu-obsnorm-c6`'s (the same job, statistics per node type, with the later seeds of
    cpu-obsnorm-c6-seeds and cpu-obsnorm-c6-seed-2), at the env steps both have reached."""
    typed, running_typed = seeded_cpu_jobs(results, CPU_OBSNORM, CPU_OBSNORM_JOBS, *CPU_OBSNORM_LATER)
    per_type = {name.removesuffix("-node-type"): job for name, job in typed.items()}
    pooled, running = seeded_cpu_jobs(results, CPU_BATCH, tuple(per_type), CPU_BATCH_SEEDS)
    running |= {name.removesuffix("-node-type"): f"per type: {text}" for name, text in running_typed.items()}
    lines = []
    for name, job in per_type.items():
        if name not in pooled:
            continue
        kind = KINDS[name.split("-")[0]]
        jobs = {"pooled over all nodes": pooled[name], "per node type": job}
        later = " and ".join(f"its seed {seed} from `{e}`" for seed, e in LATER_SEEDED.get(f"{name}-node-type", []))
        later = f", {later}" if later else ""
        text = [
            "PPO's running normaliser scales each node feature by a mean and variance. Pooled over every node (what",
            "every chapter 5 job above ran with), a feature index that holds the root's height, orientation or",
            "velocity on the root node and a joint angle or contact force on the joints is scaled by the joints'",
            "spread; per node type (`--ppo.obs_norm node_type`, now the default) each type has its own. The",
            f"{kind} at 512 steps per update with each (`experiments/run.py cpu-obsnorm-c6` for the second{later}).",
        ]
        heading = f"The observation statistics, pooled or per node type ({kind} on centipede_6, 2-core CPU)"
        figure = "cpu_obsnorm" if kind == "MLP" else f"cpu_obsnorm_{name.split('-')[0]}"
        compared = (16, figure, "centipede_6", figures, rel)
        lines += _pair_section(heading, text, jobs, compared, {k: v for k, v in running.items() if k == name})
    return lines


# The orderings issue 6 asks about: (claim, left job, metric, relation, right job), each job as
# (experiment, job name in topology_runs' naming for figure 6.1), relation ">" (left above right)
# or "≈"; "<" for KL and clipping, where lower is the claim.
CLAIMS = (
    (
        "Snowflake ≈ MLP on centipede_20",
        ("ch5-scaling", "snowflake-c20"),
        "mean_return",
        "≈",
        ("ch5-scaling", "mlp-c20"),
    ),
    ("MLP > NerveNet on centipede_20", ("ch5-scaling", "mlp-c20"), "mean_return", ">", ("ch5-scaling", "nervenet-c20")),
    (
        "lower KL with Snowflake (c20)",
        ("ch5-scaling", "snowflake-c20"),
        "policy_kl",
        "<",
        ("ch5-scaling", "nervenet-c20"),
    ),
    (
        "less clipping with Snowflake (c20)",
        ("ch5-scaling", "snowflake-c20"),
        "clip_fraction",
        "<",
        ("ch5-scaling", "nervenet-c20"),
    ),
    ("star ≈ morphology for SMP", ("ch6-topology", "smp-star"), "mean_return", "≈", ("ch6-topology", "smp-morphology")),
    (
        "star ≈ morphology for NerveNet",
        ("ch6-topology", "nervenet-star"),
        "mean_return",
        "≈",
        ("ch6-topology", "nervenet-morphology"),
    ),
    ("Amorpheus > SMP on walker++", ("ch6-walker", "amorpheus"), "mean_return", ">", ("ch6-walker", "smp")),
)


def order(a: tuple[float, float], b: tuple[float, float]) -> str:
    """'>', '<' or '≈' for two (mean, standard error) pairs: apart where the gap between the means
    is more than twice the standard error of their difference, sqrt(se_a² + se_b²); '?' where a
    standard error is unknown (one seed)."""
    (ma, sa), (mb, sb) = a, b
    bound = 2 * np.hypot(sa, sb)
    if not np.isfinite(bound):
        return "?"
    return ">" if ma - mb > bound else "<" if mb - ma > bound else "≈"


# The same orderings in the 2-core CPU runs, where they have a counterpart: claim (as in CLAIMS) ->
# (the setting, left job, right job), each job as (CPU experiment, job name); metric and relation
# as in CLAIMS. The chapter 5 pairs are on centipede_6 at 512 steps per update, where the thesis's
# claims are for centipede_20 (its Table 5.1 has the KL at every size); the chapter 6 pairs are on
# walker_7_main alone, where the thesis's are on all of walker++.
CPU_CLAIMS = {
    "Snowflake ≈ MLP on centipede_20": (
        "centipede_6",
        (CPU_BATCH, "snowflake-c6-b512"),
        (CPU_BATCH, "mlp-c6-b512"),
    ),
    "MLP > NerveNet on centipede_20": ("centipede_6", (CPU_BATCH, "mlp-c6-b512"), (CPU_BATCH, "nervenet-c6-b512")),
    "lower KL with Snowflake (c20)": (
        "centipede_6",
        (CPU_BATCH, "snowflake-c6-b512"),
        (CPU_BATCH, "nervenet-c6-b512"),
    ),
    "less clipping with Snowflake (c20)": (
        "centipede_6",
        (CPU_BATCH, "snowflake-c6-b512"),
        (CPU_BATCH, "nervenet-c6-b512"),
    ),
    "star ≈ morphology for SMP": ("walker_7_main", (CPU_TOPOLOGY, "smp-star"), (CPU_TOPOLOGY, "smp-morphology")),
    "star ≈ morphology for NerveNet": (
        "walker_7_main",
        (CPU_TOPOLOGY, "nervenet-star"),
        (CPU_TOPOLOGY, "nervenet-morphology"),
    ),
    "Amorpheus > SMP on walker++": ("walker_7_main", (CPU_WALKER, "amorpheus"), (CPU_TOPOLOGY, "smp-morphology")),
}
# chapter 5's again with the statistics per node type (cpu-obsnorm-c6's jobs, their later seeds with them)
CPU_CLAIMS |= {
    f"{claim}{PER_TYPE_CLAIM}": (setting, (CPU_OBSNORM, f"{left}-node-type"), (CPU_OBSNORM, f"{right}-node-type"))
    for claim, (setting, (experiment, left), (_, right)) in CPU_CLAIMS.items()
    if experiment == CPU_BATCH
}


def cpu_runs(results: pathlib.Path) -> dict[str, dict[str, Job]]:
    """The CPU runs the orderings compare, by experiment and job name, each with its later seeds
    where they have reached its steps (as the CPU sections show them)."""
    return {
        CPU_BATCH: seeded_cpu_jobs(results, CPU_BATCH, CPU_BATCH_JOBS, CPU_BATCH_SEEDS)[0],
        CPU_TOPOLOGY: seeded_cpu_jobs(results, CPU_TOPOLOGY, CPU_TOPOLOGY_JOBS, CPU_TOPOLOGY_SEEDS)[0],
        CPU_WALKER: seeded_cpu_jobs(results, CPU_WALKER, CPU_WALKER_JOBS)[0],
        CPU_OBSNORM: seeded_cpu_jobs(results, CPU_OBSNORM, CPU_OBSNORM_JOBS, *CPU_OBSNORM_LATER)[0],
    }


def _ordering(runs: dict[str, dict[str, Job]], left, metric: str, relation: str, right) -> tuple[str, int | None, str]:
    """(the two jobs' values with the order found, env steps per seed, verdict) for one claim, each
    job over the last 10% of the steps both have reached; a dash, None and 'not tested yet' for a
    job that has not run."""
    (ea, na), (eb, nb) = left, right
    a, b = runs[ea].get(na), runs[eb].get(nb)
    if missing := [f"{e}/{n}" for (e, n), job in ((left, a), (right, b)) if job is None]:
        return "—", None, f"not tested yet: {', '.join(missing)} not run"
    common = min(a.meta["env_steps"], b.meta["env_steps"])
    va, vb = (job.final(metric, upto=common)[:2] for job in (a, b))
    measured = order(va, vb)
    if measured == "?":
        verdict = "cannot tell (one seed)"
    elif measured == relation:
        verdict = "holds"
    elif relation == "≈":
        verdict = "apart"
    else:
        verdict = "not apart" if measured == "≈" else "reversed"
    if a.partial or b.partial:
        planned = max(a.meta["planned_steps"], b.meta["planned_steps"])
        verdict += f" so far (*partial*: {common / planned:.0%} of the planned steps)"
    return f"{na} {_fmt(*va)} {measured} {nb} {_fmt(*vb)}", common, verdict


def claims(jobs: dict[str, dict[str, Job]], cpu: dict[str, dict[str, Job]]) -> list[str]:
    """The thesis's orderings beside what the jobs show, each pair over the last 10% of the steps
    both have reached, as far as they have run; then, where `cpu` (cpu_runs) holds any of their
    counterparts, the same orderings in the 2-core CPU runs."""
    runs = {**jobs, "ch6-topology": topology_runs(jobs["ch6-walker"], jobs["ch6-topology"])}
    lines = [
        "## The thesis's orderings, as far as the jobs have run",
        "",
        "Each pair over the last 10% of the env steps both jobs have reached (mean over seeds, s.e.); two",
        "numbers are called apart where their gap is more than twice the standard error of the",
        "difference, else ≈. The reasons for each verdict are in the sections below and the notes.",
        "",
        "| thesis | here | steps per seed | verdict |",
        "|---|---|---|---|",
    ]
    rows, cpu_steps = [], []  # the CPU table's, of the claims whose CPU runs have both run
    # chapter 5's claims again on ch5-node-type's jobs (per-type statistics): in the GPU table once
    # any has run, in the CPU one as their CPU runs have
    typed = [
        (f"{claim}{PER_TYPE_CLAIM}", (PER_TYPE, left[1]), metric, relation, (PER_TYPE, right[1]))
        for claim, left, metric, relation, right in CLAIMS
        if left[0] == "ch5-scaling"
    ]
    for claim, left, metric, relation, right in (*CLAIMS, *typed):
        if jobs.get(PER_TYPE) or not claim.endswith(PER_TYPE_CLAIM):
            here, steps, verdict = _ordering(runs, left, metric, relation, right)
            lines.append(f"| {claim} | {here} | {'—' if steps is None else f'{steps:,}'} | {verdict} |")
        if claim in CPU_CLAIMS:
            setting, cpu_left, cpu_right = CPU_CLAIMS[claim]
            here, steps, verdict = _ordering(cpu, cpu_left, metric, relation, cpu_right)
            if steps is not None:
                rows.append(f"| {claim} | {setting} | {here} | {steps:,} | {verdict} |")
                cpu_steps.append(steps)
    if rows:
        lines += [
            "",
            "The same orderings in the 2-core CPU runs (their sections below), judged the same way. These are",
            "smaller settings: centipede_6 for the chapter 5 claims, walker_7_main alone for chapter 6's, at",
            f"{min(cpu_steps):,} to {max(cpu_steps):,} env steps per seed. A verdict here says how those runs",
            "came out, not whether the thesis's ordering holds at its size.",
            "",
            "| thesis | 2-core CPU, on | here | steps per seed | verdict |",
            "|---|---|---|---|---|",
            *rows,
        ]
    return lines + [""]


def report(results: pathlib.Path, out: pathlib.Path) -> str:
    jobs = load(results)
    figures = out.parent / "media" / "results"
    rel = "media/results"
    lines = [
        "# Results: the thesis's chapters 5 and 6 with amorph",
        "",
        "Generated by `python experiments/report.py` from the raw results in `experiments/results/`, which",
        "`python experiments/run.py` writes (the exact command of every job is in its meta.json and below).",
        "Three seeds per job, vmapped in one jit. Numbers marked *partial* come from runs that stopped",
        "before their planned steps.",
        "",
        "## What has run",
        "",
        *_status_table(jobs),
        "",
        *claims(jobs, cpu_runs(results)),
        *chapter5(jobs["ch5-scaling"], figures, rel),
        *node_type(jobs["ch5-scaling"], jobs[PER_TYPE], figures, rel),
        *minibatch(jobs, figures, rel),
        *cpu_batch(results, figures, rel),
        *frozen(jobs["ch5-frozen"], figures, rel),
        *cpu_frozen(results, figures, rel),
        *chapter6(jobs["ch6-walker"], jobs["ch6-topology"], figures, rel),
        *cpu_topology(results, figures, rel),
        *cpu_walker(results, figures, rel),
        *cpu_obsnorm(results, figures, rel),
        "## Commands",
        "",
    ]
    cpu = [
        *cpu_jobs(results),
        *cpu_jobs(results, CPU_FROZEN, CPU_FROZEN_JOBS),
        *cpu_jobs(results, CPU_FROZEN_SEEDS, CPU_FROZEN_JOBS),
        *cpu_jobs(results, CPU_TOPOLOGY, CPU_TOPOLOGY_JOBS),
        *cpu_jobs(results, CPU_TOPOLOGY_SEEDS, CPU_TOPOLOGY_JOBS),
        *cpu_jobs(results, CPU_WALKER, CPU_WALKER_JOBS),
        *cpu_jobs(results, CPU_OBSNORM, CPU_OBSNORM_JOBS),
    ]
    for job in [*(j for exp in jobs.values() for j in exp.values()), *cpu]:
        lines.append(f"- `{job.meta['command']}` ({job.meta['device']}, {job.meta['train_wall_s']:.0f} s)")
    if not any(jobs.values()):
        lines.append("None yet: `python experiments/run.py --list` prints every job's command.")
    notes = ROOT / "experiments" / "notes.md"
    if notes.exists():
        lines += ["", notes.read_text().strip()]
    text = "\n".join(lines) + "\n"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    for stale in figures.glob("*.png"):  # figures of jobs the page no longer shows (renamed, removed)
        if f"{rel}/{stale.name}" not in text:
            stale.unlink()
    return text


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", default=str(ROOT / "experiments" / "results"))
    p.add_argument("--out", default=str(ROOT / "docs" / "results.md"))
    args = p.parse_args(argv)
    report(pathlib.Path(args.results), pathlib.Path(args.out))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
