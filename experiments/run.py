"""The thesis's chapter 5 and 6 experiments as named jobs, run piece by piece on a GPU.

    python experiments/run.py --list                          # every experiment, job and command
    python experiments/run.py ch5-scaling --budget-s 540      # run what is not finished yet
    python experiments/run.py ch5-scaling --only snowflake-c20 --total-steps 2000000
    python experiments/run.py ch5-scaling ch5-node-type --only ch5-scaling/nervenet-c20 ch5-node-type/snowflake-c20
    python experiments/run.py ch6-walker --parallel 2            # two jobs at once on one GPU
    python experiments/run.py ch6-walker --eval               # eval.py tables of the policies as they are
    python experiments/run.py ch5-scaling --only snowflake-c20 --eval --eval-episodes 5   # a quick one
    python experiments/run.py ch5-scaling --no-eval --budget-s 540   # train only; --eval later, on a CPU
    python experiments/run.py cpu-frozen-c6-seeds --stop-at-steps 307200   # stop short, stay partial
    python experiments/run.py --park ch5-frozen/centipede_6-frozen-sets   # not carried for now
    python experiments/report.py                              # docs/results.md from the results

A job is one train.py run (three seeds vmapped in one jit) and the eval.py tables that belong to it,
run right after training on the same machine (checkpoints of thousands of environments stay in
experiments/runs/, which git ignores). Raw results land in experiments/results/EXP/JOB/: progress
CSVs per seed and the job's train.log, gzip-compressed (seed_<n>.csv.gz, train.log.gz), eval.json
files and meta.json (command, card, date, wall time, steps and whether the run reached its planned
steps). A job that already finished is skipped; one that ran out of the budget keeps what it logged
and is marked partial, so every session adds results; one whose budget leaves no room for a start-up
before its stop signal (a longer one for a job that starts afresh) is not started at all. A partial
job whose run folder is still there (a later call on the same machine) resumes from its last
checkpoint (a TD3 job's every CHECKPOINT_EVERY updates, a PPO job's every PPO_CHECKPOINT_STEPS env
steps, and when stopped); its wall time adds up over the calls. The run folder holds the job's own
record (JOB_RECORD, its log), of which results/ gets copies, so a working tree that brings older
copies of results/ (a device call re-sends the checkout) changes nothing. To go on on another
machine, `--pack runs.tgz` writes the run folders without their checkpoints and TensorBoard events
(logs, records and the newest portable export of each seed, TD3's made lean where it is large);
unpacked into experiments/runs/ there, a partial job continues from its export with fresh
environments (PPO exactly; TD3 with an empty replay buffer, and from a lean export from its
parameters alone, with fresh targets and optimiser), which its record lists call by call. What a
checkout carries is experiments/resume.tgz; `--park EXP/JOB` takes a partial job that will not train
for a while out of it (git keeps it, and experiments/parked.json names the commit), `--unpark` puts
it back. A partial job whose run folder is not there (parked, or the pack not unpacked) is not run:
training would start it again and write over its results (`--rerun` does that on purpose).

`--scale smoke` shrinks every job to a few updates on a handful of environments and writes to
experiments/results-smoke/ (a check of the pipeline, never a result).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import dataclasses
import datetime
import gzip
import io
import json
import os
import pathlib
import shlex
import shutil
import signal
import subprocess
import sys
import tarfile
import time

from amorph.logging import seed_progress, update_seconds  # numpy only: no JAX at start-up

ROOT = pathlib.Path(__file__).resolve().parent.parent
SEEDS = 3
CHECKPOINT_EVERY = 20  # updates; a job stopped by the budget resumes from its last checkpoint
JOB_RECORD = "job.json"  # in the run folder: the job's meta.json as it stands (copied to results/)
CENTIPEDES = (6, 8, 12, 20)
TRANSFER = (6, 8, 10, 12, 14, 18, 20)  # zero-shot sizes of figure 5.8

# The thesis's PPO batch: 2,048 steps per seed and update (256 environments x 8 steps), 8 minibatches
# of 256, 10 epochs, i.e. 4,883 updates in 1e7 steps. GPU-sized batches of 32,768 steps (1,024
# environments x 32) keep the card busier but make 16x fewer updates, and PPO's clip bounds how far
# one update moves the policy: at 32,768 the centipede policies learned only to end their episodes
# (experiments/notes.md; kept as the ch5-batch and ch5-minibatch ablations).
_PPO_ENVS, _PPO_ROLLOUT, _PPO_MINIBATCHES = 256, 8, 8
# Appendix A.2 took the smallest batch that still trained: 2,048 for NerveNet throughout, and for
# Snowflake 512 on centipede_6 and centipede_8 (2,048 on the larger ones), always in 8 minibatches.
# Figure 5.6 took 256 on centipede_6 for every frozen set.
_SNOWFLAKE_ENVS = {6: 64, 8: 64}  # x 8 steps: 512 steps per update
_FROZEN_ENVS = 32  # x 8 steps: 256 steps per update
_GPU_BATCH = {"envs": 1024, "rollout": 32}  # the ablations' 32,768 steps per seed and update
# ch5-scaling's and ch5-frozen's jobs pool the observation statistics over all nodes, as every one
# of them did before per-type statistics existed (PPOConfig.obs_norm), so that those jobs stay one
# method; ch5-node-type repeats ch5-scaling per type, and cpu-obsnorm-c6 measures on the CPU what
# per-type statistics change (experiments/notes.md)
_CENTIPEDE_OBS_NORM = "feature"
# PPO jobs checkpoint every this many env steps per seed (rounded to whole updates), and when stopped
PPO_CHECKPOINT_STEPS = 655_360
_TD3_GPU = ("--physics", "fast", "--td3.num_envs", "1024", "--td3.updates_per_step", "0.0625")
_SMOKE = {  # flags, and env steps for two updates of that batch (walker++ train: 4 morphologies)
    "ppo": (("--ppo.num_envs", "2", "--ppo.rollout", "8", "--ppo.minibatches", "2", "--ppo.epochs", "1"), 32),
    "td3": (("--td3.num_envs", "1", "--td3.warmup", "8", "--td3.steps_per_update", "8", "--td3.replay_size", "64"), 64),
}


@dataclasses.dataclass(frozen=True)
class Eval:
    name: str  # results file eval-<name>.json
    args: tuple[str, ...]  # eval.py arguments after the run folders


@dataclasses.dataclass(frozen=True)
class Job:
    name: str
    algo: str
    args: tuple[str, ...]  # train.py arguments (without run dir, seeds, steps)
    total_steps: int = 10_000_000
    evals: tuple[Eval, ...] = ()
    checkpoint_every: int = CHECKPOINT_EVERY  # updates
    seeds: int = SEEDS
    first_seed: int = 0  # train.py --seed: seeds first_seed, first_seed + 1, ... (more seeds of a job run before)
    log_every: int = 1  # train.py --log-every: updates per progress row (on its resumes too)


def _centipede(
    kind: str,
    n: int,
    evals=(),
    minibatches: int = _PPO_MINIBATCHES,
    suffix: str = "",
    envs: int = _PPO_ENVS,
    rollout: int = _PPO_ROLLOUT,
    obs_norm: str = _CENTIPEDE_OBS_NORM,
) -> Job:
    args = ("--preset", f"{kind}-centipede20", "--morphologies", f"centipede_{n}", "--physics", "fast")
    args += ("--ppo.num_envs", str(envs), "--ppo.rollout", str(rollout), "--ppo.minibatches", str(minibatches))
    args += ("--ppo.obs_norm", obs_norm)
    every = max(1, PPO_CHECKPOINT_STEPS // (envs * rollout))
    return Job(f"{kind}-c{n}{suffix}", "ppo", args, evals=evals, checkpoint_every=every)


_TRANSFER_EVAL = (Eval("transfer", ("--morphologies", ",".join(f"centipede_{n}" for n in TRANSFER))),)
FROZEN = {  # figure 5.6: train one group, freeze the rest (the snowflake preset trains the updater and type embedding)
    "train-all": "",
    "train-encoder": "embedding,messages,updater,decoder",
    "train-messages": "encoder,embedding,updater,decoder",
    "train-updater": "encoder,embedding,messages,decoder",
    "train-decoder": "encoder,embedding,messages,updater",
}
_FROZEN_BASE = _centipede("snowflake", 6, envs=_FROZEN_ENVS)  # figure 5.6's jobs: this one with groups frozen
# each frozen set as a job of its own (the CPU runs of figure 5.6)
FROZEN_JOBS = tuple(
    dataclasses.replace(_FROZEN_BASE, name=f"centipede_6-{name}", args=_FROZEN_BASE.args + ("--policy.frozen", groups))
    for name, groups in FROZEN.items()
)


def _sweep_entry(groups: str) -> str:
    """A --policy.frozen set as an entry of --policy.frozen_sweep: its groups joined by "+"."""
    return groups.replace(",", "+") or "none"


def frozen_lane(groups: str) -> str:
    """The folder of the sweep's lanes that freeze `groups` (a --policy.frozen value)."""
    from amorph.models import lane_name  # noqa: PLC0415  (imports JAX: only when needed)

    return lane_name(tuple(g for g in groups.split(",") if g))


# Table 6.1, and beside the training curve (exploration noise, episodes cut short where a call's
# fresh start states begin) the deterministic return on the four robots it trained on
_WALKER_EVALS = (
    Eval("zero-shot", ("--benchmark", "walker++", "--split", "test")),
    Eval("train-robots", ("--benchmark", "walker++", "--split", "train")),
)


def _walker(kind: str, topology: str | None = None, evals=(), sized=_TD3_GPU, refill: int = 0) -> Job:
    preset = "amorpheus-walker++" if kind == "transformer" else "smp-walker++"
    args = ("--preset", preset, *sized)
    if refill:  # updates that refill the buffer a move to a fresh machine emptied, before learning goes on
        args += ("--td3.refill_updates", str(refill))
    if kind == "nervenet":
        args += ("--policy.kind", "nervenet")
    if topology:
        args += ("--policy.topology", topology)
    if kind == "smp" and topology == "star":  # walker_7_main's 7 nodes hang from its torso: 6 children
        args += ("--policy.max_children", "6")
    name = {"transformer": "amorpheus", "smp": "smp", "nervenet": "nervenet"}[kind] + (
        f"-{topology}" if topology else ""
    )
    return Job(name, "td3", args, evals=evals)


# figure 6.1: SMP passes messages along a tree, so it has no fully connected variant (6.1a-b); NerveNet has (6.1c)
_SMP_TOPOLOGIES, _NERVENET_TOPOLOGIES = ("morphology", "star", "line"), ("morphology", "star", "line", "full")
# SMP's walker++ job fell after its move to a fresh machine; going on from the same exports with 5
# updates of refill first kept most of its training return (bench/RESULTS.md, sixty-third attempt), so
# the SMP jobs that start later refill after a move. An uninterrupted run never refills.
_SMP_REFILL = 5
_TOPOLOGY_JOBS = tuple(("smp", t) for t in _SMP_TOPOLOGIES) + tuple(("nervenet", t) for t in _NERVENET_TOPOLOGIES)


# NerveNet's graphs side by side, two per job (3 seeds x 2 topologies in one jit), each topology's
# seeds in a folder of their own. Two jobs, not one of 12 lanes: a job continues on a fresh machine
# from its lanes' lean exports, 3.5 MB each for NerveNet's actor and twin critics (1.16 + 2.32 MB
# of float32 parameters), and a call carries 64 MiB in all: the wheels and the rest of the checkout
# take 25 MB of it, and ch5-frozen's 15 lanes 26 MB while that job is partial. SMP's graphs run
# as jobs of their own (its star needs 6 children a node, the others 3), and its morphology graph
# is ch6-walker's SMP job (the same command), which report.py shows here too.
def _nervenet_sweep(topologies: tuple[str, ...]) -> Job:
    base = _walker("nervenet")
    name = "nervenet-" + "-".join(topologies)
    return dataclasses.replace(base, name=name, args=base.args + ("--policy.topology_sweep", ",".join(topologies)))


def _scaling_job(kind: str, n: int, obs_norm: str = _CENTIPEDE_OBS_NORM) -> Job:
    """Figure 5.7's job of `kind` on centipede_n (with figure 5.8's transfer eval on centipede_20)."""
    envs = _SNOWFLAKE_ENVS.get(n, _PPO_ENVS) if kind == "snowflake" else _PPO_ENVS
    return _centipede(kind, n, evals=_TRANSFER_EVAL if n == 20 else (), envs=envs, obs_norm=obs_norm)


EXPERIMENTS: dict[str, tuple[Job, ...]] = {
    # figure 5.7 and table 5.1 / figure 5.11 (KL and clipped fraction are in every progress.csv);
    # figure 5.8 from the evals of the centipede_20 jobs
    "ch5-scaling": tuple(_scaling_job(kind, n) for n in CENTIPEDES for kind in ("snowflake", "mlp", "nervenet")),
    # the same jobs with the observation statistics kept per node type (the default since
    # 2026-12-25), under a folder of their own so that no pooled result is written over; the
    # centipede_20 ones first, whose root the pooled statistics diluted most
    "ch5-node-type": tuple(
        _scaling_job(kind, n, obs_norm="node_type")
        for n in sorted(CENTIPEDES, key=lambda n: n != 20)
        for kind in ("snowflake", "mlp", "nervenet")
    ),
    # the centipede_20 Snowflake job at GPU-sized batches, 32,768 steps per update (16x fewer updates):
    # in minibatches of 2,048 (ch5-minibatch, 48,800 Adam steps in 1e7 steps) and of the thesis's 256
    # (ch5-batch, the thesis's 390,000 Adam steps); the chapter 5 jobs ran so until 2026-12-17
    "ch5-minibatch": (_centipede("snowflake", 20, minibatches=16, suffix="-mb2048", **_GPU_BATCH),),
    "ch5-batch": (_centipede("snowflake", 20, minibatches=128, suffix="-b32768", **_GPU_BATCH),),
    # figure 5.6: its five frozen sets side by side in one jit (3 seeds x 5 sets), each set's seeds
    # in a folder of their own (what 15 lanes cost against 3: bench/gpu_lanes.sh)
    "ch5-frozen": (
        dataclasses.replace(
            _FROZEN_BASE,
            name="centipede_6-frozen-sets",
            # 39,062 updates a lane: at the 234 bytes a row that its CSVs hold, a row per update
            # would make 15 CSVs of 9 MB, more than a call can carry beside the rest
            log_every=10,
            args=_FROZEN_BASE.args + ("--policy.frozen_sweep", ",".join(map(_sweep_entry, FROZEN.values()))),
        ),
    ),
    # figure 6.4 and table 6.1
    "ch6-walker": (_walker("transformer", evals=_WALKER_EVALS), _walker("smp", evals=_WALKER_EVALS)),
    # figure 6.1
    "ch6-topology": (
        *(_walker("smp", topology, refill=_SMP_REFILL) for topology in _SMP_TOPOLOGIES[1:]),
        _nervenet_sweep(_NERVENET_TOPOLOGIES[:2]),
        _nervenet_sweep(_NERVENET_TOPOLOGIES[2:]),
    ),
}

# Experiments sized for a 2-core development CPU (one seed each; run them by name, e.g.
# `python experiments/run.py cpu-topology-walker --parallel 7 --budget-s 6000`), for when no GPU
# comes; the report gives each a section of its own.
# walker_7_main alone (the walker whose graphs differ most), 8 environments, 1 gradient step per 4 env steps
_TD3_CPU = (
    "--morphologies", "walker_7_main", "--physics", "fast", "--td3.num_envs", "8", "--td3.updates_per_step", "0.25"
)  # fmt: skip
CPU_EXPERIMENTS: dict[str, tuple[Job, ...]] = {
    # figure 6.1's jobs, as small as the CPU needs
    "cpu-topology-walker": tuple(
        dataclasses.replace(_walker(kind, topology, sized=_TD3_CPU), total_steps=100_000, seeds=1, checkpoint_every=10)
        for kind, topology in _TOPOLOGY_JOBS
    ),
}
# figure 6.4's question (Amorpheus against SMP) on the same walker and budget as cpu-topology-walker,
# whose smp-morphology job is the SMP side; three seeds vmapped in one run
CPU_EXPERIMENTS["cpu-walker-amorpheus"] = (
    dataclasses.replace(_walker("transformer", sized=_TD3_CPU), total_steps=100_000, checkpoint_every=10),
)
# seeds 1 and 2 of each of its jobs (vmapped in one run each), beside seed 0 in the report
CPU_EXPERIMENTS["cpu-topology-walker-seeds"] = tuple(
    dataclasses.replace(job, seeds=2, first_seed=1) for job in CPU_EXPERIMENTS["cpu-topology-walker"]
)
# seeds 1 and 2 of figure 5.6's jobs as seed 0 ran on the CPU with train.py (results/cpu-frozen-c6:
# 256 steps per update, the learning rate decaying to 0 at 1,001,472 steps), beside it in the report
CPU_EXPERIMENTS["cpu-frozen-c6-seeds"] = tuple(
    dataclasses.replace(
        job,
        name=job.name.removeprefix("centipede_6-"),
        total_steps=1_001_472,
        seeds=2,
        first_seed=1,
        checkpoint_every=100,
    )
    for job in FROZEN_JOBS
)
# seeds 1 and 2 of the three policies at 512 steps per update on centipede_6 (results/cpu-batch-c6: seed 0
# of each with train.py, stopped at update 698), vmapped in one run each
CPU_EXPERIMENTS["cpu-batch-c6-seeds"] = tuple(
    dataclasses.replace(
        _centipede(kind, 6, envs=64, suffix="-b512"), total_steps=1_001_472, seeds=2, first_seed=1, checkpoint_every=200
    )
    for kind in ("mlp", "snowflake", "nervenet")
)
# cpu-batch-c6-seeds's MLP job (seeds 0-2 as there) with the observation statistics per node type,
# and cpu-batch-c6's Snowflake (whose frozen encoder takes the scaled features as they come) and
# NerveNet jobs (seed 0 of each)
CPU_EXPERIMENTS["cpu-obsnorm-c6"] = tuple(
    dataclasses.replace(
        _centipede(kind, 6, envs=64, suffix="-b512-node-type", obs_norm="node_type"),
        total_steps=1_001_472,
        checkpoint_every=200,
        seeds=seeds,
    )
    for kind, seeds in (("mlp", SEEDS), ("snowflake", 1), ("nervenet", 1))
)
# seed 1 of cpu-obsnorm-c6's Snowflake and NerveNet jobs, beside seed 0 in the report (one seed a
# run: two vmapped took about twice one seed's time on the 2-core CPU, cpu-batch-c6-seeds, so a
# run of one fits a session and loses nothing)
CPU_EXPERIMENTS["cpu-obsnorm-c6-seeds"] = tuple(
    dataclasses.replace(job, first_seed=1) for job in CPU_EXPERIMENTS["cpu-obsnorm-c6"] if job.seeds == 1
)
# seed 2 of the same jobs, the third seed of each (an experiment of its own, as its run folders hold
# seed 1's)
CPU_EXPERIMENTS["cpu-obsnorm-c6-seed-2"] = tuple(
    dataclasses.replace(job, first_seed=2) for job in CPU_EXPERIMENTS["cpu-obsnorm-c6-seeds"]
)
ALL_EXPERIMENTS = {**EXPERIMENTS, **CPU_EXPERIMENTS}


def _log_flags(job: Job) -> list[str]:
    """train.py's --log-every for `job`, on its first call and its resumes (it is not in the config)."""
    return ["--log-every", str(job.log_every)] if job.log_every > 1 else []


def command(job: Job, run_dir: pathlib.Path, total_steps: int, scale: str) -> list[str]:
    cmd = [sys.executable, "train.py", *job.args, "--seeds", str(job.seeds), "--total_steps", str(total_steps)]
    if job.first_seed:
        cmd += ["--seed", str(job.first_seed)]
    cmd += _log_flags(job)
    if scale == "smoke":
        cmd += list(_SMOKE[job.algo][0])
    return cmd + ["--checkpoint_every", str(job.checkpoint_every), "--run-dir", str(run_dir)]


def shown(cmd: list[str]) -> str:
    """A command from `command` as a user types it: `python` for this interpreter, quoted as a shell
    reads it (an empty --policy.frozen too)."""
    return shlex.join(["python", *cmd[1:]])


def resumable(job: Job, run_dir: pathlib.Path, total_steps: int, scale: str) -> bool:
    """Whether `run_dir` holds a checkpoint or portable export of every seed of exactly this job's
    configuration (a run stopped by the budget: on this machine, or its folder carried from
    another without the checkpoints), so that the job continues from it instead of starting over."""
    if not (run_dir / "config.json").is_file():
        return False
    from amorph import checkpoint, config  # noqa: PLC0415  (imports JAX: only when needed)

    argv = command(job, run_dir, total_steps, scale)[2:]
    wanted = config.from_args(config.parser("run").parse_args(argv))
    try:
        saved = checkpoint.read_config(run_dir)
    except (OSError, ValueError):
        return False
    if wanted.devices == 0:  # "all local devices": train.py writes the number it resolved
        wanted = dataclasses.replace(wanted, devices=saved.devices)
    return saved == wanted and checkpoint.resumable(saved, run_dir)


STOP_GRACE_S = 90.0  # before the budget ends, train.py is asked to checkpoint and stop
CHECKPOINT_S = 30.0  # allowed for writing the checkpoint after the last update
# What a resumed job needs before its stop signal: its start-up (34-98 s measured for TD3 on walker++
# on an H100 and an H200, from a checkpoint or an export) and the start of its first update. A
# budget that leaves less would stop train.py before it trains at all, and only add an empty call.
START_UP_S = 120.0
# A job that starts afresh compiles every program of its policy and robot first: 281 s on an H200
# that had no cache of them (bench/RESULTS.md, seventy-third attempt), and a budget that left 201 s
# stopped one on an H100 before its first update, with no checkpoint to go on from (seventy-second).
FRESH_START_UP_S = 300.0


def gzipped(src: pathlib.Path, target: pathlib.Path) -> None:
    """`src` gzip-compressed into `target`, the same bytes for the same text (no time stamp in
    the header). results/ keeps its logs so: it is committed, and a device call carries the whole
    checkout in its 64 MiB (figure 5.6's sweep alone keeps 15 CSVs and a train.log there)."""
    with src.open("rb") as f, target.open("wb") as out, gzip.GzipFile(fileobj=out, mode="wb", mtime=0) as z:
        shutil.copyfileobj(f, z)


def _seed_name(csv: pathlib.Path, run_dir: pathlib.Path, job: Job) -> str:
    """seed_<n> of a seed's progress.csv (a one-seed run keeps it in the run folder: its first seed),
    <variant>/seed_<n> in a sweep (frozen-<groups>, topology-<name>)."""
    return f"seed_{job.first_seed}" if csv.parent == run_dir else csv.parent.relative_to(run_dir).as_posix()


def stop_grace(run_dir: pathlib.Path) -> float:
    """How long before the budget ends train.py is asked to stop: STOP_GRACE_S, or, for a job
    whose updates take longer (a TD3 walker++ update takes 60-140 s on an H200, and train.py
    finishes the update it is in before it checkpoints), 1.1 times its slowest update so far
    plus CHECKPOINT_S, so that the kill at the end never takes a call's updates with it."""
    slowest = max((seconds for c in seed_progress(run_dir) for _, _, seconds in update_seconds(c)), default=0.0)
    return max(STOP_GRACE_S, 1.1 * slowest + CHECKPOINT_S)


def _train(cmd: list[str], log, budget: float, env: dict | None = None, grace: float | None = None):
    """Run train.py for at most `budget` seconds: SIGTERM `grace` (STOP_GRACE_S unless given)
    before the end (train.py finishes its update, checkpoints and exits), a kill at the end. Its
    exit code, or "stopped"."""
    grace = STOP_GRACE_S if grace is None else grace
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, env=env)
    try:
        return proc.wait(timeout=max(1.0, budget - grace))
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=grace)
        return "stopped"
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        return "killed"


PORTABLE = "portable export (fresh environments)"
PORTABLE_TD3 = "portable export (fresh environments, empty replay buffer)"
PORTABLE_LEAN = (
    "lean portable export (parameters only: fresh optimiser, targets = parameters; "
    "fresh environments, empty replay buffer)"
)


def _resume_kind(run_dir: pathlib.Path) -> str:
    from amorph import checkpoint  # noqa: PLC0415

    saved = checkpoint.read_config(run_dir)
    dirs = checkpoint.seed_dirs(saved, run_dir)
    if checkpoint.resume_source(dirs) == "checkpoint":
        return "checkpoint"
    if saved.algo != "td3":
        return PORTABLE
    return PORTABLE_LEAN if any(checkpoint.portable_is_lean(d) for d in dirs) else PORTABLE_TD3


def _device() -> str:
    try:
        out = subprocess.run(
            ["nvidia-smi", "--query-gpu=name", "--format=csv,noheader"], capture_output=True, text=True, check=True
        )
        return out.stdout.strip().splitlines()[0]
    except (OSError, subprocess.CalledProcessError, IndexError):
        return f"{os.cpu_count()}-core CPU"


def _last_logged(csv: pathlib.Path) -> tuple[int, int]:
    """(update, env steps) of a seed's last progress.csv row; (0, 0) before its first."""
    lines = csv.read_text().strip().splitlines() if csv.exists() else []
    if len(lines) < 2:
        return 0, 0
    update, done = lines[-1].split(",")[:2]
    return int(update), int(done)


def _env_steps(csv: pathlib.Path) -> int:
    return _last_logged(csv)[1]


def _whole_updates(steps: int, update: int, done: int) -> int:
    """Where train.py stops a run of `steps` env steps per seed: after whole updates (the learners
    run steps // steps-per-update of them, at least one), so 1e7 steps at 2,048 an update end at
    9,998,336. The steps per update come from the seed's last logged update (`update`, at `done`
    env steps); `steps` itself before any."""
    per_update = done // max(1, update)
    return per_update * max(1, steps // per_update) if per_update else steps


def _reached(seeds: list[pathlib.Path], steps: int) -> tuple[int, int]:
    """(env steps every seed has reached, where train.py ends them: `steps` in whole updates), each
    seed's log read once."""
    logged = [_last_logged(c) for c in seeds]
    done = min((d for _, d in logged), default=0)
    return done, min((_whole_updates(steps, u, d) for u, d in logged), default=steps)


def _status(rc, done: int, end: int) -> str:
    """'finished' where train.py ran to its end (exit 0, not a budget's stop) and every seed got
    there, else 'partial'."""
    return "finished" if rc == 0 and done >= end else "partial"


def _at_its_end(before: dict, run_dir: pathlib.Path, steps: int) -> bool:
    """Whether the last call's train.py was stopped by the budget (SIGTERM: it checkpoints and
    exits) only after every seed had logged its last update."""
    done, end = _reached(seed_progress(run_dir), steps)
    return before.get("train_exit") == "stopped" and done >= end


def run_job(exp: str, job: Job, args) -> dict | None:
    results = results_dir(exp, job, args.scale)
    run_dir = run_folder(exp, job, args.scale)
    steps = args.total_steps or (job.total_steps if args.scale == "full" else _SMOKE[job.algo][1])
    planned = command(job, run_dir.relative_to(ROOT), steps, args.scale)  # train.py runs in ROOT
    # A job stopped by the budget continues from its checkpoint on the same machine (a later
    # call), or from its portable export where its folder was carried without the checkpoints
    # (which, for thousands of environments, are too large to move; see --pack). The job's own
    # record (JOB_RECORD, its log) lives in the run folder, which travels with the job; the copies
    # in results/ are what a call hands back, and a call's working tree may hold older ones.
    record = run_dir / JOB_RECORD
    before = json.loads(record.read_text()) if record.exists() else {}
    resumed = before.get("status") == "partial" and resumable(job, run_dir, steps, args.scale)
    started = time.time()
    budget = max(1.0, args.deadline - started)
    grace = stop_grace(run_dir) if resumed else STOP_GRACE_S
    start_up, kind = (START_UP_S, "start-up") if resumed else (FRESH_START_UP_S, "fresh start-up")
    if budget - grace < start_up:  # before anything of the run folder is touched
        print(
            f"[{exp}/{job.name}] not run: {budget:.0f} s of budget, less the {grace:.0f} s kept for its "
            f"slowest update and checkpoint, leave under the {start_up:.0f} s of a {kind}",
            flush=True,
        )
        return None
    trains = not (resumed and _at_its_end(before, run_dir, steps))
    if resumed:
        cmd = [sys.executable, "train.py", "--resume", str(run_dir.relative_to(ROOT)), *_log_flags(job)]
        resumes = [*before.get("resumes", []), *([_resume_kind(run_dir)] if trains else [])]
        calls = before.get("calls", [])
    else:
        if run_dir.exists():
            shutil.rmtree(run_dir)
        cmd, resumes, calls = planned, [], []
    if args.stop_at_steps:  # a planned stop short of the job's steps: the job stays partial
        cmd = [*cmd, "--stop-at-steps", str(args.stop_at_steps)]
    run_dir.mkdir(parents=True, exist_ok=True)
    if not trains:  # a restore would only cost a start-up: the job goes on to its tables
        print(f"[{exp}/{job.name}] trained to its end by the last call: train.py not run", flush=True)
        rc = 0
    else:
        print(f"[{exp}/{job.name}] {shown(cmd)}", flush=True)
        with open(run_dir / "train.log", "a" if resumed else "w") as log:  # a resumed log goes on
            rc = _train(cmd, log, budget, job_environment(args.parallel), grace)
    seeds = seed_progress(run_dir)
    done, end = _reached(seeds, steps)
    if trains:
        wall = round(time.time() - started, 1)
        call = {"date": datetime.date.today().isoformat(), "device": _device(), "wall_s": wall, "env_steps": done}
        if args.stop_at_steps:
            call["stop_at_steps"] = args.stop_at_steps
        calls = [*calls, call]
    meta = {
        "experiment": exp,
        "job": job.name,
        "command": shown(planned),
        "resumed": resumed,
        "resumes": resumes,  # how each resume of this job continued
        "calls": calls,  # every invocation that trained this job: date, card, wall time, steps reached
        "device": " + ".join(dict.fromkeys(c["device"] for c in calls)),
        "date": calls[-1]["date"] if calls else datetime.date.today().isoformat(),  # the last training
        "scale": args.scale,
        "train_wall_s": round(sum(c["wall_s"] for c in calls), 1),
        "train_exit": rc,
        "planned_steps": steps,
        "end_steps": end,  # planned_steps in whole updates: where train.py stops
        "env_steps": done,
        "status": _status(rc, done, end),
        "evals": _earlier_evals(results, before) if resumed else {},  # `--eval`s of the policies so far
    }
    if meta["status"] == "finished" and not args.no_eval:
        meta["evals"] = _merge_evals(meta["evals"], _evaluate(job, seeds, results, args))
    record.write_text(json.dumps(meta, indent=2) + "\n")
    results.mkdir(parents=True, exist_ok=True)
    for csv in seeds:
        target = results / f"{_seed_name(csv, run_dir, job)}.csv.gz"
        target.parent.mkdir(parents=True, exist_ok=True)
        gzipped(csv, target)
    gzipped(run_dir / "train.log", results / "train.log.gz")
    shutil.copy(record, results / "meta.json")
    total = meta["train_wall_s"]
    print(f"[{exp}/{job.name}] {meta['status']}: {done:,} env steps per seed in {total:.0f} s", flush=True)
    return meta


def _earlier_evals(results: pathlib.Path, before: dict) -> dict:
    """The `--eval` tables of a resumed job, each with the steps its policies had: from its record,
    or from results/ where they were made after the run folder was packed (the later of the two)."""
    meta = results / "meta.json"
    copied = json.loads(meta.read_text()).get("evals", {}) if meta.exists() else {}
    evals = {**copied, **before.get("evals", {})}
    for name, ev in copied.items():  # the later of two tables of one name
        if ev.get("env_steps", 0) > evals[name].get("env_steps", 0):
            evals[name] = ev
    return evals


def _merge_evals(kept: dict, ran: dict) -> dict:
    """The records of the tables just run over those kept, except where one failed (an exit code
    other than 0, or "timeout") and a table made earlier stands: its eval.json is what results/
    holds (beside its eval.log; the failed one writes eval-failed.log), so its record stays, and the
    failure is noted on it as `failed_later`."""
    merged = dict(kept)
    for name, ev in ran.items():
        earlier = kept.get(name, {})
        if ev["exit"] != 0 and earlier.get("exit") == 0:
            merged[name] = {**earlier, "failed_later": {k: ev[k] for k in ("exit", "wall_s", "date", "env_steps")}}
        else:
            merged[name] = ev
    return merged


def _evaluate(job: Job, seeds: list[pathlib.Path], results: pathlib.Path, args) -> dict:
    """The job's eval.py tables, each into results/eval-NAME/; their exit codes, wall times, card and
    the env steps per seed of the policies evaluated."""
    evals = {}
    steps = min(_env_steps(c) for c in seeds)
    env = job_environment(args.parallel)  # its share of the GPU's memory, as the jobs training beside it have
    for ev in job.evals:
        out = results / f"eval-{ev.name}"
        episodes = 2 if args.scale == "smoke" else args.eval_episodes
        # paths relative to ROOT (eval.py runs there), so that its table and log name no machine's paths
        ecmd = [sys.executable, "eval.py", *(str(p.parent.relative_to(ROOT)) for p in seeds), *ev.args]
        ecmd += ["--episodes", str(episodes)]
        ecmd += ["--out", str(out.relative_to(ROOT))]
        t0 = time.time()
        left = max(1.0, args.deadline - t0)
        try:
            proc = subprocess.run(ecmd, check=False, cwd=ROOT, capture_output=True, text=True, timeout=left, env=env)
            erc = proc.returncode
            # a failed table leaves the eval.json of an earlier one, and the log that goes with it
            log = out / ("eval.log" if erc == 0 else "eval-failed.log")
            log.parent.mkdir(parents=True, exist_ok=True)
            log.write_text(proc.stdout + proc.stderr)
        except subprocess.TimeoutExpired:
            erc = "timeout"
        evals[ev.name] = {
            "exit": erc,
            "wall_s": round(time.time() - t0, 1),
            "args": list(ev.args),
            "device": _device(),
            "date": datetime.date.today().isoformat(),
            "env_steps": steps,
            "episodes": episodes,
        }
    return evals


def evaluate_now(exp: str, job: Job, args) -> dict | None:
    """`--eval`: the job's eval.py tables on its run folder as it stands (a partial job's policies
    at the steps they reached, which the record keeps beside each table). None where the job has
    not run here."""
    run_dir = run_folder(exp, job, args.scale)
    record = run_dir / JOB_RECORD
    seeds = seed_progress(run_dir)
    if not job.evals or not record.exists() or not seeds:
        return None
    results = results_dir(exp, job, args.scale)
    meta = json.loads(record.read_text())
    # judged again, so that a record written when whole updates short of planned_steps counted as
    # partial (before end_steps) says finished where train.py ran to its end
    done, meta["end_steps"] = _reached(seeds, meta["planned_steps"])
    meta["status"] = _status(meta.get("train_exit"), done, meta["end_steps"])
    ran = _evaluate(job, seeds, results, args)
    meta["evals"] = _merge_evals(_earlier_evals(results, meta), ran)  # results/ may hold a later table
    record.write_text(json.dumps(meta, indent=2) + "\n")
    results.mkdir(parents=True, exist_ok=True)
    shutil.copy(record, results / "meta.json")
    for name, ev in ran.items():
        kept = meta["evals"][name]
        print(
            f"[{exp}/{job.name}] eval {name}: exit {ev['exit']}, {ev['wall_s']:.0f} s, "
            f"policies at {ev['env_steps']:,} env steps per seed"
            + (f"; the table of {kept['env_steps']:,} steps stands" if "failed_later" in kept else ""),
            flush=True,
        )
    return meta


def job_environment(parallel: int) -> dict:
    """The environment of a train.py process when `parallel` jobs share the machine's GPUs: each
    preallocates its share of their memory (JAX's default takes 75% for one process) unless
    XLA_PYTHON_CLIENT_MEM_FRACTION is set already."""
    env = dict(os.environ)
    if parallel > 1:
        env.setdefault("XLA_PYTHON_CLIENT_MEM_FRACTION", f"{0.9 / parallel:.3f}")
    return env


def _is_td3(seed_dir: pathlib.Path) -> bool:
    """Whether the run whose seed keeps its files in `seed_dir` trains TD3 (config.json is in the
    run folder: `seed_dir` itself for one seed, its parent for several)."""
    for folder in (seed_dir, seed_dir.parent):
        if (folder / "config.json").is_file():
            return json.loads((folder / "config.json").read_text()).get("algo") == "td3"
    return False


# What a pack leaves out of each run folder (folders and files by name): the checkpoints (too large
# to move), and the TensorBoard events and learning_curve.png, which the machine that trained keeps;
# progress.csv, packed and copied to results/, holds every scalar of both. (A sweep's 15 lanes wrote
# 6.8 MB of events in 532 updates.)
LEFT_BEHIND = {"checkpoints", "tensorboard", "learning_curve.png"}

# A TD3 export larger than this many bytes is packed lean (parameters alone). An Amorpheus export
# takes 19 MB a seed, a lean one 4.8 MB, and NerveNet's about 14 MB and 3.5 MB: those a call could not
# carry whole. An SMP export takes about 0.9 MB a seed (a lean one 0.22 MB): leaving out its
# optimiser and targets would save a call little, and a resume that keeps them changes one thing
# fewer than a lean one (the emptied replay buffer and the fresh start states stay).
LEAN_ABOVE = 2_000_000


def picked(experiment: str, job: str, only) -> bool:
    """Whether --only's names (None: every job) pick `job` of `experiment`: by its name, which may
    stand in several experiments (snowflake-c20 in ch5-scaling and ch5-node-type), or as EXP/JOB."""
    return only is None or job in only or f"{experiment}/{job}" in only


def pack(out: pathlib.Path, scale: str, runs: pathlib.Path = ROOT / "experiments/runs", only=None) -> None:
    """experiments/runs/SCALE (the jobs named in `only`, or all) as a .tgz without LEFT_BEHIND and
    with the newest portable export of each seed only, TD3's made lean where it takes more than
    LEAN_ABOVE bytes."""
    if not (runs / scale).is_dir():
        print(f"{runs / scale}: no run folders to pack", flush=True)
        return
    from amorph import checkpoint  # noqa: PLC0415

    with tarfile.open(out, "w:gz") as tar:
        for path in sorted(p for p in (runs / scale).rglob("*") if p.is_file()):
            rel = path.relative_to(runs)  # SCALE/EXP/JOB/...
            if LEFT_BEHIND & set(rel.parts) or not picked(rel.parts[1], rel.parts[2], only):
                continue
            if path.parent.name != "portable":
                tar.add(path, arcname=str(rel))
                continue
            if path != checkpoint.latest_export(path.parent.parent):
                continue
            data = path.read_bytes()
            if _is_td3(path.parent.parent) and len(data) > LEAN_ABOVE:
                data = checkpoint.lean_export(data)  # an export already lean stays as it is
            info = tar.gettarinfo(path, arcname=str(rel))
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    print(f"{out}: {out.stat().st_size / 1e6:.1f} MB; unpack with tar -xzf {out.name} -C experiments/runs", flush=True)


def _records(pack: pathlib.Path) -> dict[str, dict]:
    """{run folder (SCALE/EXP/JOB): its job record} of a pack; {} where there is no pack."""
    if not pack.is_file():
        return {}
    with tarfile.open(pack, "r:gz") as tar:
        return {
            str(pathlib.PurePosixPath(m.name).parent): json.loads(tar.extractfile(m).read())
            for m in tar.getmembers()
            if m.isfile() and pathlib.PurePosixPath(m.name).name == JOB_RECORD
        }


def _finished_before(folder: str, records: dict[str, dict]) -> bool:
    """Whether the job of a run folder (SCALE/EXP/JOB) had finished before the pack being
    collected: by its record in the pack carried until now, or by its meta.json in results/ as it
    stands (a record that `--eval` judged again here is newer in results/ than in the pack)."""
    scale, exp, name = folder.split("/")
    return _finished(exp, name, scale) or records.get(folder, {}).get("status") == "finished"


def _rewrite_pack(dst: pathlib.Path, *sources: tuple[tarfile.TarFile, object]) -> None:
    """`dst` becomes the members of each (open pack, keep) source whose name `keep` accepts, in
    order, written through a temporary file: `dst` is whole or as it was (a source may be `dst`)."""
    tmp = dst.with_name(dst.name + ".tmp")
    with tarfile.open(tmp, "w:gz") as out:
        for tar, keep in sources:
            for m in tar.getmembers():
                if keep(m.name):
                    out.addfile(m, tar.extractfile(m) if m.isfile() else None)
    tmp.replace(dst)


def _under(name: str, folders) -> bool:
    """Whether a pack member's name is one of `folders` (SCALE/EXP/JOB) or inside it."""
    return any(name == f or name.startswith(f + "/") for f in folders)


# Run folders taken out of experiments/resume.tgz (`--park`), each with the commit whose resume.tgz
# still holds it: a partial job that will not train for a while need not travel with every call
# (figure 5.6's sweep took 26 MB of a 34 MB pack, room the jobs' compilation cache needs).
PARKED = "experiments/parked.json"
RESUME = "experiments/resume.tgz"


def parked() -> dict[str, dict]:
    """{run folder (SCALE/EXP/JOB): {"commit": ..., "env_steps": ...}} of the parked jobs."""
    path = ROOT / PARKED
    return json.loads(path.read_text()) if path.exists() else {}


def _git(*args: str, must: bool = True) -> bytes | None:
    """git's output in ROOT; where git fails, an error naming it, or None where not `must`."""
    out = subprocess.run(["git", "-C", str(ROOT), *args], check=False, capture_output=True)
    if out.returncode and must:
        raise SystemExit(f"git {' '.join(args)}: {out.stderr.decode().strip()}")
    return None if out.returncode else out.stdout


def park(folders: list[str]) -> None:
    """Take the run folders (SCALE/EXP/JOB) out of experiments/resume.tgz, recording the commit
    whose resume.tgz holds them; `unpark` puts them back. The pack must be committed as it is, so
    that git keeps what leaves it."""
    resume = ROOT / RESUME
    if _git("show", f"HEAD:{RESUME}", must=False) != resume.read_bytes():
        raise SystemExit(f"{RESUME} differs from its last commit: commit it first, so that git keeps what is parked")
    records = _records(resume)
    missing = [f for f in folders if f not in records]
    if missing:
        raise SystemExit(f"not in {RESUME}: {', '.join(missing)} (it holds {', '.join(sorted(records)) or 'none'})")
    commit = _git("rev-parse", "HEAD").decode().strip()
    entries = parked() | {f: {"commit": commit, "env_steps": records[f].get("env_steps")} for f in folders}
    with tarfile.open(resume, "r:gz") as tar:
        _rewrite_pack(resume, (tar, lambda name: not _under(name, folders)))
    (ROOT / PARKED).write_text(json.dumps(entries, indent=2, sort_keys=True) + "\n")


def unpark(folders: list[str]) -> None:
    """Put parked run folders back into experiments/resume.tgz from the commit that held them."""
    entries = parked()
    missing = [f for f in folders if f not in entries]
    if missing:
        raise SystemExit(f"not parked: {', '.join(missing)} (parked: {', '.join(sorted(entries)) or 'none'})")
    resume = ROOT / RESUME
    for folder in folders:
        held = io.BytesIO(_git("show", f"{entries[folder]['commit']}:{RESUME}"))
        with tarfile.open(resume, "r:gz") as now, tarfile.open(fileobj=held, mode="r:gz") as then:
            others, its = (lambda name, f=folder: not _under(name, [f])), (lambda name, f=folder: _under(name, [f]))
            _rewrite_pack(resume, (now, others), (then, its))
        del entries[folder]
        (ROOT / PARKED).write_text(json.dumps(entries, indent=2, sort_keys=True) + "\n")


def carry_pack(new: pathlib.Path, resume: pathlib.Path) -> list[str]:
    """`resume` (the pack a checkout carries to the next machine) becomes the pack `new`, less the
    run folders of jobs that had finished before it (`_finished_before`) and of parked jobs (which a
    warm machine may still hold); the folders left out. Run it before the call's results/ are
    unpacked here.

    A job that finished in the call that packed `new` stays once, so that its final exports are
    committed (git keeps them in that commit's experiments/resume.tgz); the next collect leaves it
    out, since the jobs still to train are all a machine needs, and a call's room (64 MiB with the
    wheels) then holds the compilation cache too (bench/gpu_collect.sh). Written through a
    temporary file: `resume` is whole or as it was."""
    records, held = _records(resume), parked()
    done = {folder for folder in _records(new) if _finished_before(folder, records) or folder in held}
    with tarfile.open(new, "r:gz") as tar:
        _rewrite_pack(resume, (tar, lambda name: not _under(name, done)))
    return sorted(done)


def _stranded(exp: str, job: Job, scale: str) -> str | None:
    """Why `exp`/`job` must not train now, or None: results/ records it partial, but its run folder
    is not here to go on from, so training would start it again and write over its results."""
    meta = results_dir(exp, job, scale) / "meta.json"
    if not meta.exists() or (run_folder(exp, job, scale) / JOB_RECORD).exists():
        return None
    record = json.loads(meta.read_text())
    steps = record.get("env_steps") or 0
    if record.get("status") != "partial" or not steps:
        return None
    where, name = f"{scale}/{exp}/{job.name}", f"{exp}/{job.name}"
    if held := parked().get(where):
        return (
            f"{name} is parked (its run folder, {steps:,} env steps per seed, is in {RESUME} at commit "
            f"{held['commit'][:12]}): `python experiments/run.py --unpark {name}`, commit, then run it"
        )
    return (
        f"{name} has trained {steps:,} env steps per seed, but its run folder experiments/runs/{where} is "
        f"missing (unpack {RESUME} into experiments/runs/); --rerun trains it again from the start"
    )


def run_folder(exp: str, job: Job, scale: str) -> pathlib.Path:
    """Where train.py writes the job (checkpoints included; git ignores it)."""
    return ROOT / "experiments/runs" / scale / exp / job.name


def results_dir(exp: str, job: Job, scale: str) -> pathlib.Path:
    return _results_of(exp, job.name, scale)


def _results_of(exp: str, name: str, scale: str) -> pathlib.Path:
    return ROOT / ("experiments/results" if scale == "full" else "experiments/results-smoke") / exp / name


def _finished(exp: str, name: str, scale: str) -> bool:
    """Whether results/ records job NAME of `exp` as finished (by name: a pack's run folder names it so)."""
    meta = _results_of(exp, name, scale) / "meta.json"
    return meta.exists() and json.loads(meta.read_text())["status"] == "finished"


def _packs(args) -> None:
    """--pack, --carry-pack, --park and --unpark: what travels between machines."""
    if args.pack:
        pack(pathlib.Path(args.pack), args.scale, only=args.only)
    elif args.carry_pack:
        new, resume = map(pathlib.Path, args.carry_pack)
        held = parked()
        for folder in carry_pack(new, resume):
            why = "parked" if folder in held else "finished before this pack"
            print(f"{resume}: left out {folder} ({why})", flush=True)
    else:
        folders = [f"{args.scale}/{name}" for name in args.park or args.unpark]
        (park if args.park else unpark)(folders)
        for folder in folders:
            print(f"{RESUME}: {folder} {'parked' if args.park else 'back'}", flush=True)


def _chosen(p: argparse.ArgumentParser, experiments: list[str], only) -> list[str]:
    """The experiments named (all of EXPERIMENTS where none are), after checking that they and
    --only's jobs exist."""
    if unknown := [e for e in experiments if e not in ALL_EXPERIMENTS]:
        p.error(f"unknown experiment(s) {', '.join(unknown)}; known: {', '.join(ALL_EXPERIMENTS)}")
    chosen = experiments or list(EXPERIMENTS)
    names = {n for e in chosen for j in ALL_EXPERIMENTS[e] for n in (j.name, f"{e}/{j.name}")}
    if unknown := [n for n in only or () if n not in names]:
        p.error(f"--only: no job {', '.join(unknown)} in {', '.join(chosen)}")
    return chosen


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "experiments",
        nargs="*",
        help=f"any of {', '.join(EXPERIMENTS)} (default: all of these), or of {', '.join(CPU_EXPERIMENTS)} (CPU-sized)",
    )
    p.add_argument("--list", action="store_true", help="print every job's train.py command and exit")
    p.add_argument(
        "--only", nargs="*", default=None, help="jobs to run or pack, by name or as EXPERIMENT/JOB (default: all)"
    )
    p.add_argument("--budget-s", type=float, default=540.0, help="wall-clock budget of this invocation")
    p.add_argument("--total-steps", type=int, default=None, help="override the jobs' 1e7 steps (marked partial)")
    p.add_argument(
        "--stop-at-steps",
        type=int,
        default=None,
        metavar="N",
        help="stop each job at N env steps per seed (train.py --stop-at-steps), keeping it partial and resumable",
    )
    p.add_argument("--scale", choices=["full", "smoke"], default="full")
    p.add_argument("--rerun", action="store_true", help="run finished jobs again")
    p.add_argument(
        "--eval",
        action="store_true",
        help="instead of training, run the jobs' eval.py tables on their run folders as they stand (partial too)",
    )
    p.add_argument(
        "--no-eval",
        action="store_true",
        help="train only: a job that finishes leaves its eval.py tables to a later --eval (on a CPU, sparing the GPU)",
    )
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=100,
        metavar="N",
        help="episodes per seed and morphology in the eval.py tables (fewer for a quick table on a CPU)",
    )
    p.add_argument("--pack", metavar="TGZ", help="write the run folders without checkpoints to TGZ and exit")
    p.add_argument(
        "--carry-pack",
        nargs=2,
        metavar=("NEW", "RESUME"),
        help="make RESUME the pack NEW, less the jobs RESUME already held finished, and exit",
    )
    p.add_argument(
        "--park",
        nargs="+",
        metavar="EXP/JOB",
        help=f"take partial jobs' run folders out of {RESUME} (git keeps them; {PARKED} says where) and exit",
    )
    p.add_argument("--unpark", nargs="+", metavar="EXP/JOB", help=f"put parked jobs back into {RESUME} and exit")
    p.add_argument(
        "--parallel", type=int, default=1, help="jobs run at once, sharing the GPU (for jobs too small to fill it)"
    )
    args = p.parse_args(argv)
    if args.parallel < 1:
        p.error(f"--parallel must be >= 1, got {args.parallel}")
    if args.eval and args.no_eval:
        p.error("--eval and --no-eval: choose one")
    if args.eval_episodes < 1:
        p.error(f"--eval-episodes must be >= 1, got {args.eval_episodes}")
    if args.pack or args.carry_pack or args.park or args.unpark:
        _packs(args)
        return 0
    chosen = _chosen(p, args.experiments, args.only)
    if args.list:
        for exp in chosen:
            for job in (j for j in ALL_EXPERIMENTS[exp] if picked(exp, j.name, args.only)):
                run_dir = pathlib.Path("experiments/runs/full") / exp / job.name
                print(f"{exp}/{job.name}: {shown(command(job, run_dir, job.total_steps, 'full'))}")
        return 0
    if args.stop_at_steps is not None and args.stop_at_steps < 1:
        p.error(f"--stop-at-steps must be positive, got {args.stop_at_steps}")
    args.deadline = time.time() + args.budget_s
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    if args.eval:
        chosen_jobs = [(e, j) for e in chosen for j in ALL_EXPERIMENTS[e] if picked(e, j.name, args.only)]
        done = [m for e, j in chosen_jobs if (m := evaluate_now(e, j, args)) is not None]
        print(f"{len(done)} job(s) evaluated", flush=True)
        return 0
    todo = [
        (exp, job)
        for exp in chosen
        for job in ALL_EXPERIMENTS[exp]
        if picked(exp, job.name, args.only) and (args.rerun or not _finished(exp, job.name, args.scale))
    ]

    stranded = {(e, j.name): why for e, j in todo if not args.rerun and (why := _stranded(e, j, args.scale))}
    for why in stranded.values():
        print(f"not run: {why}", flush=True)
    todo = [(exp, job) for exp, job in todo if (exp, job.name) not in stranded]

    def start(item) -> bool:
        return time.time() <= args.deadline - 30 and run_job(*item, args) is not None

    # Jobs in order, `parallel` at a time (threads that wait on train.py processes).
    with concurrent.futures.ThreadPoolExecutor(args.parallel) as pool:
        ran = sum(pool.map(start, todo))
    if ran < len(todo):
        print(f"budget spent with {len(todo) - ran} job(s) not started; run again to continue", flush=True)
    print(f"{ran} job(s) run", flush=True)
    return 1 if stranded else 0


if __name__ == "__main__":
    sys.exit(main())
