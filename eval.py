"""Evaluate trained checkpoints zero-shot on any morphologies and report a table.

    python eval.py runs/seed0 runs/seed1 runs/seed2 --benchmark walker++ --split test
    python eval.py runs/default-0 --morphologies cheetah_2_front,cheetah_3_back
    python eval.py runs/default-0 --xml path/to/robot.xml
    python eval.py runs/amorpheus --morphologies walker_7_main --video walker.mp4 --attention attention.png

Runs `--episodes` episodes per morphology in a jitted batch of its own (the deterministic mean
action unless `--stochastic`; the morphologies' programs compile side by side, one per core, and
on a GPU the seeds of one experiment step together in their morphology's program), prints
mean return, its standard error and the mean episode length per morphology, and writes eval.json
and eval.csv. Several run folders (seeds) aggregate as in the thesis's Table 6.1: the mean over
seeds of the per-seed means, with the standard error over seeds. --video renders the first run's
first episode of every morphology offscreen (MUJOCO_GL, default egl: see amorph/render.py);
--attention plots a transformer policy's attention within the first morphology's rollout.
"""

from __future__ import annotations

import amorph.xla_flags  # (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse
import concurrent.futures
import csv
import functools
import json
import os
import pathlib
import sys
import time

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering for --video, read when mujoco loads

import jax  # noqa: E402
import numpy as np  # noqa: E402

import envs  # noqa: E402
import morphologies  # noqa: E402
import train  # noqa: E402
from amorph import checkpoint, render, rollout  # noqa: E402
from amorph.models import GraphSpec, make_policy  # noqa: E402


def aggregate(per_run: list[np.ndarray]) -> tuple[float, float]:
    """(mean, standard error) of episode returns: over episodes for one run, else over the runs'
    means (the mean over seeds of per-seed means, its standard error over seeds)."""
    if len(per_run) == 1:
        r = np.asarray(per_run[0], np.float64)
        return float(r.mean()), float(r.std(ddof=1) / np.sqrt(len(r))) if len(r) > 1 else 0.0
    means = np.array([np.mean(np.asarray(r, np.float64)) for r in per_run])
    return float(means.mean()), float(means.std(ddof=1) / np.sqrt(len(means)))


def policy_for(run_dir, targets, episodes: int, episode_length: int | None, physics: str | None = None):
    """(config, env over `targets` with `episodes` environments each, policy, params, policy_input)
    of a checkpoint; a clear error where its policy cannot act on a target, found from the run's
    config before the checkpoint is read. Seeds of one experiment share the env and the policy.
    `physics` (a name in envs.PHYSICS) replaces the solver settings the run trained with."""
    run_dir = pathlib.Path(run_dir)
    config = checkpoint.read_config(run_dir)
    if config.lanes > 1:
        names = config.policy.lane_names
        where = f"{names[0][: names[0].index('-')]}-*/seed_*" if names else "seed_*"
        raise ValueError(f"{run_dir} holds {config.lanes} runs side by side; evaluate its {where} folders")
    runner = _runner(config)
    length = episode_length or config.episode_length
    trained = runner.learner.env
    largest = _largest(tuple(targets))
    if config.policy.kind == "mlp" and largest > trained.max_nodes:
        raise ValueError(
            f"{run_dir}: the MLP policy was trained for {trained.max_nodes} nodes; "
            f"it cannot act on a robot with {largest}"
        )
    env, policy = _batch(
        tuple(targets), episodes, length, trained.scheme, trained.max_nodes, physics or config.physics, config.policy
    )
    saved = (checkpoint.manager(run_dir).latest_step(), checkpoint.latest_portable(run_dir))
    state = _learner_state(run_dir.resolve(), saved, config)
    return config, env, policy, state.params["policy"], runner.learner.policy_input(state, policy)


@functools.cache
def _batch(targets: tuple, episodes: int, episode_length: int, scheme: str, trained_nodes: int, physics, policy_config):
    """(env, policy) of a target set for a run's policy, built once per process: the seeds of an
    experiment share them, and so share one compiled rollout (`_compiled`)."""
    env = envs.make(
        list(targets),
        num_envs=episodes,
        features=scheme,
        physics=physics,
        episode_length=episode_length,
        max_nodes=trained_nodes if policy_config.kind == "mlp" else None,
    )
    return env, make_policy(policy_config, GraphSpec.from_env(env, policy_config.topology))


@functools.cache
def _largest(targets: tuple) -> int:
    """The most nodes of any robot in `targets` (an unknown name or a bad XML errs here)."""
    return max(envs.load(t).num_nodes for t in morphologies.resolve(list(targets)))


@functools.cache
def _runner(config):
    """The run's learner lifted as it trained: its own device count (the saved state has that
    leading axis; no devices are needed to read it, so a run trained on several GPUs evaluates on
    one, or on a CPU)."""
    return train.lifted(config if config.devices else train.resolve_devices(config))


@functools.cache
def _learner_state(run_dir: pathlib.Path, saved: tuple, config):
    """One replica of the learner state of the run's newest save (`saved`: its newest checkpoint
    and export steps, so a later save is read anew), read once per process: the table and the
    pictures share it."""
    runner = _runner(config)
    state = checkpoint.restore_learner(run_dir, runner.abstract())
    return runner.replica(checkpoint.learner_fields(state))


def evaluate_run(
    run_dir, targets, episodes: int, stochastic: bool, episode_length: int | None, seed: int, physics: str | None = None
):
    """{morphology: (returns [episodes], lengths [episodes] in control steps)} for one checkpoint."""
    return evaluate_runs([run_dir], targets, episodes, stochastic, episode_length, seed, physics=physics)[0]


def evaluate_runs(
    runs,
    targets,
    episodes: int,
    stochastic: bool,
    episode_length: int | None,
    seed: int,
    together: bool | None = None,
    physics: str | None = None,
):
    """`evaluate_run` of every run folder, in order. Each morphology is a batch and a compiled
    rollout of its own, so that the rollouts compile side by side (`_compiled`) and each stops when
    its own episodes are over. With `together` (the default off a CPU), runs that share the
    morphology's env and policy (the seeds of one experiment) step together in that rollout, their
    parameters and normalisers stacked and the rollout vmapped over them: on a GPU one step of a
    small batch costs about its launch latency, so three seeds should take about the time of one. On
    a CPU, where a step costs its arithmetic, that saves nothing and loses each seed's own early stop
    (Table 6.1 of three Amorpheus seeds: 122 s together, 95 s one after another; bench/RESULTS.md),
    so there each run steps alone, all through one compiled program. Either way every run sees the
    same start states (the key of `seed` and the morphology), as if evaluated alone. `physics`
    replaces the runs' own solver settings (`policy_for`)."""
    if together is None:
        together = jax.default_backend() != "cpu"
    key = jax.random.PRNGKey(seed)
    calls = []  # (env, policy, indices of the runs, arguments: stacked over the runs where together)
    for k, name in enumerate(morphologies.resolve(targets)):
        parts = [policy_for(r, [name], episodes, episode_length, physics)[1:] for r in runs]
        key_k = jax.random.fold_in(key, k)
        if not together:
            calls += [(env, policy, [i], (key_k, params, pi)) for i, (env, policy, params, pi) in enumerate(parts)]
            continue
        groups: dict = {}
        for i, (env, policy, params, pi) in enumerate(parts):
            groups.setdefault((env, policy, jax.tree_util.tree_structure((params, pi))), []).append(i)
        for (env, policy, _), members in groups.items():
            stacked = jax.tree.map(lambda *x: np.stack(x), *[parts[i][2:] for i in members])
            calls.append((env, policy, members, (key_k, *stacked)))
    start = time.perf_counter()
    programs = _compiled([(env, policy, not stochastic, together, args) for env, policy, _, args in calls])
    print(f"{len(set(map(id, programs)))} rollout(s) ready in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    out = [{} for _ in runs]
    for (env, _, members, args), program in zip(calls, programs, strict=True):
        start = time.perf_counter()
        returns, lengths = jax.device_get(program(*args)[:2])
        if not together:
            returns, lengths = returns[None], lengths[None]
        for j, i in enumerate(members):
            out[i][env.names[0]] = (returns[j], lengths[j])
        print(f"  {env.names[0]}: {len(members)} run(s) in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return out


_PROGRAMS: dict = {}  # compiled rollouts by (env, policy, deterministic, argument structure and shapes)


def _compiled(calls):
    """The compiled rollout of each (env, policy, deterministic, over_runs, args): traced one after
    another, then compiled in threads, one per core (XLA compiles outside Python's lock), so that a
    table over seven centipedes compiles in the time of its largest few, not of all seven in one
    program; kept for the seeds after the first."""

    def key(env, policy, deterministic, over_runs, args):
        shapes = tuple((np.shape(x), getattr(x, "dtype", type(x))) for x in jax.tree_util.tree_leaves(args))
        return env, policy, deterministic, over_runs, jax.tree_util.tree_structure(args), shapes

    todo = {}
    for env, policy, deterministic, over_runs, args in calls:
        k = key(env, policy, deterministic, over_runs, args)
        if k not in _PROGRAMS and k not in todo:
            todo[k] = rollout.compiled(env, policy, env.episode_length, deterministic, over_runs=over_runs).lower(*args)
    with concurrent.futures.ThreadPoolExecutor(max(1, min(len(todo), os.cpu_count() or 1))) as pool:
        _PROGRAMS.update(zip(todo, pool.map(lambda lowered: lowered.compile(), todo.values()), strict=True))
    return [_PROGRAMS[key(*call)] for call in calls]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", help="run folders written by train.py (several: seeds)")
    p.add_argument("--morphologies", default=None, help="comma-separated names")
    p.add_argument("--benchmark", default=None, help=f"one of {', '.join(morphologies.BENCHMARKS)}")
    p.add_argument("--split", default="test", choices=["train", "test"])
    p.add_argument("--xml", nargs="*", default=[], help="XML files of robots to evaluate")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--episode-length", type=int, default=None, help="default: the run's own")
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of the mean")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--physics",
        default=None,
        choices=list(envs.PHYSICS),
        help="solver settings to evaluate under (default: the run's own), e.g. a policy trained fast, originally",
    )
    p.add_argument(
        "--seeds-together",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="step the runs (seeds) together, one vmapped rollout per morphology (default: on a GPU, not on a CPU)",
    )
    p.add_argument("--out", default=None, help="folder for eval.json and eval.csv (default RUN/eval)")
    p.add_argument("--video", default=None, metavar="FILE", help="render a rollout of each morphology (.mp4, .gif)")
    p.add_argument("--attention", default=None, metavar="FILE", help="attention maps of a transformer policy (.png)")
    p.add_argument("--video-steps", type=int, default=300, help="control steps rendered per morphology")
    return p


def targets_of(args: argparse.Namespace) -> list[str]:
    """What the command line names to evaluate: XML paths, then morphologies, then a benchmark's split."""
    targets = list(args.xml)
    if args.morphologies:
        targets += [n for n in args.morphologies.split(",") if n]
    if args.benchmark:
        targets += morphologies.resolve([args.benchmark], args.split)
    return targets


def main(argv=None) -> int:
    p = parser()
    args = p.parse_args(argv)
    amorph.xla_flags.use_compilation_cache()  # the seeds' rollouts are one program: compiled once
    targets = targets_of(args)
    if not targets:
        p.error("name what to evaluate: --morphologies, --benchmark or --xml")
    if args.episodes < 1:
        p.error("--episodes must be >= 1")
    try:
        per_run = evaluate_runs(
            args.runs,
            targets,
            args.episodes,
            args.stochastic,
            args.episode_length,
            args.seed,
            args.seeds_together,
            args.physics,
        )
    except (FileNotFoundError, KeyError, ValueError) as err:
        print(f"error: {err.args[0] if err.args else err}", file=sys.stderr)
        return 1
    rows = []
    print(
        f"{'morphology':28s} {'mean return':>12s} {'s.e.':>9s} {'length':>8s}"
        f"   ({len(args.runs)} run(s) x {args.episodes} episodes)"
    )
    for name in per_run[0]:
        mean, se = aggregate([r[name][0] for r in per_run])
        length = float(np.mean([r[name][1] for r in per_run]))
        rows.append(
            {
                "morphology": name,
                "mean_return": mean,
                "standard_error": se,
                "mean_length": length,  # control steps, over every run's episodes
                "per_run_returns": [r[name][0].tolist() for r in per_run],
                "per_run_lengths": [r[name][1].astype(int).tolist() for r in per_run],
            }
        )
        print(f"{name:28s} {mean:12.1f} {se:9.1f} {length:8.1f}")
    out = pathlib.Path(args.out or pathlib.Path(args.runs[0]) / "eval")
    out.mkdir(parents=True, exist_ok=True)
    meta = {
        "runs": args.runs,
        "episodes": args.episodes,
        "stochastic": args.stochastic,
        "physics": args.physics,  # None: each run's own
        "results": rows,
    }
    (out / "eval.json").write_text(json.dumps(meta, indent=2))
    with (out / "eval.csv").open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["morphology", "mean_return", "standard_error", "mean_length"])
        for row in rows:
            writer.writerow([row["morphology"], row["mean_return"], row["standard_error"], row["mean_length"]])
    print(f"wrote {out / 'eval.json'} and {out / 'eval.csv'}")
    if args.video or args.attention:
        try:
            pictures(args, targets)
        except (ValueError, RuntimeError, ImportError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
    return 0


def pictures(args, targets) -> None:
    """The first run's rollout of every target as a video, and/or its attention maps."""
    config, env, policy, params, policy_input = policy_for(args.runs[0], targets, 1, args.episode_length, args.physics)
    steps = min(args.video_steps, args.episode_length or config.episode_length)
    rec = render.record(env, policy, params, policy_input, jax.random.PRNGKey(args.seed), steps, not args.stochastic)
    if args.attention:
        print(f"wrote {render.plot_attention(env, rec, args.attention)}")
    if args.video:
        print(f"wrote {render.write_video(env, rec, args.video)}")


if __name__ == "__main__":
    sys.exit(main())
