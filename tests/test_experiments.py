"""experiments/: every job's command is a valid train.py configuration; the report's numbers by hand."""

import argparse
import dataclasses
import gzip
import json
import os
import pathlib
import shlex
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
from flax import serialization

import envs
import eval as evaluate
import morphologies
from amorph import config as config_lib
from amorph.models import GraphSpec, make_policy

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "experiments"))

import report  # noqa: E402
import run  # noqa: E402


@pytest.mark.parametrize("exp", list(run.ALL_EXPERIMENTS))
def test_every_job_is_a_valid_config(exp, tmp_path):
    for job in run.ALL_EXPERIMENTS[exp]:
        for scale in ("full", "smoke"):
            argv = run.command(job, tmp_path / job.name, job.total_steps, scale)[2:]
            args = config_lib.parser("x").parse_args(argv)
            config = config_lib.from_args(args)
            assert config.algo == job.algo and config.seeds == job.seeds and config.seed == job.first_seed
            assert config.physics == "fast"
    # the thesis's 3 seeds per job; on the CPU, all at once or seed 0 alone first, and a later job
    # adds the others (or the next one: a run of one seed fits a session)
    for job in run.ALL_EXPERIMENTS[exp]:
        if exp not in run.CPU_EXPERIMENTS:
            assert (job.first_seed, job.seeds) == (0, run.SEEDS)
        elif job.first_seed == 0:
            assert job.seeds in (1, run.SEEDS)
        else:
            assert job.first_seed + job.seeds <= run.SEEDS


@pytest.mark.parametrize("exp", list(run.ALL_EXPERIMENTS))
def test_every_jobs_policy_builds_on_its_robots(exp):
    """The policy's host-side graph (SMP's children too) on the robots it trains on and is evaluated
    on: a job that could not start is caught here, not on the GPU."""
    for job in run.ALL_EXPERIMENTS[exp]:
        argv = run.command(job, "d", job.total_steps, "full")[2:]
        config = config_lib.from_args(config_lib.parser("x").parse_args(argv))
        robot_sets = [morphologies.resolve(config.morphologies, config.split)]  # trained on together
        for ev in job.evals:  # eval.py builds the policy on each robot alone
            robot_sets += [[name] for name in evaluate.targets_of(evaluate.parser().parse_args(["d", *ev.args]))]
        for names in robot_sets:
            morphs = [envs.load(name) for name in names]
            for policy in config.policy.lanes:  # each graph of a topology sweep
                spec = GraphSpec.from_morphologies(morphs, policy.topology, max(m.num_nodes for m in morphs), 8)
                make_policy(policy, spec)


def test_chapter6_topology_jobs_are_figure_6_1s():
    expected = {f"smp-{t}" for t in ("morphology", "star", "line")} | {
        f"nervenet-{t}" for t in ("morphology", "star", "line", "full")
    }
    cpu = {job.name: job for job in run.CPU_EXPERIMENTS["cpu-topology-walker"]}
    assert set(cpu) == expected

    def config(job):
        return config_lib.from_args(config_lib.parser("x").parse_args(run.command(job, "d", 1000, "full")[2:]))

    # on the GPU: NerveNet's four graphs as two sweeps, whose lanes are the four jobs one by one
    # would be; SMP's star and line; SMP's morphology graph is ch6-walker's SMP job, the same run
    gpu = {job.name: job for job in run.EXPERIMENTS["ch6-topology"]}
    assert set(gpu) == {"smp-star", "smp-line", "nervenet-morphology-star", "nervenet-line-full"}
    for name in ("nervenet-morphology-star", "nervenet-line-full"):
        swept = config(gpu[name])
        for i, t in enumerate(name.split("-")[1:]):
            alone = config(run._walker("nervenet", t))
            assert swept.lane(3 * i) == dataclasses.replace(alone, seeds=1)
    walker_smp = next(job for job in run.EXPERIMENTS["ch6-walker"] if job.name == "smp")
    assert config(walker_smp) == config(run._walker("smp", "morphology"))
    # SMP's star and line refill the buffer after a move, and differ from the plain job in that alone
    for t in ("star", "line"):
        moved = config(gpu[f"smp-{t}"])
        assert moved.td3.refill_updates == run._SMP_REFILL > 0
        assert moved == dataclasses.replace(config(run._walker("smp", t)), td3=moved.td3)
        assert dataclasses.replace(moved.td3, refill_updates=0) == config(run._walker("smp", t)).td3
    # the CPU-sized experiments have names of their own (a plain `run.py` runs EXPERIMENTS only)
    assert not set(run.CPU_EXPERIMENTS) & set(run.EXPERIMENTS)


def test_chapter5_jobs_take_the_thesis_batch_of_each_policy_and_size(capsys):
    def ppo(job):  # (steps per update, minibatch size) as full scale runs them
        config = config_lib.from_args(config_lib.parser("x").parse_args(run.command(job, "d", 1000, "full")[2:]))
        steps = config.ppo.num_envs * config.ppo.rollout
        return steps, steps // config.ppo.minibatches

    jobs = {job.name: job for job in run.EXPERIMENTS["ch5-scaling"]}
    # appendix A.2: Snowflake 512 on centipede_6 and 8, 2,048 above; NerveNet (and the MLP) 2,048; 8 minibatches
    assert ppo(jobs["snowflake-c6"]) == ppo(jobs["snowflake-c8"]) == (512, 64)
    assert ppo(jobs["snowflake-c12"]) == ppo(jobs["snowflake-c20"]) == (2048, 256)
    assert {ppo(jobs[f"{kind}-c{n}"]) for kind in ("mlp", "nervenet") for n in run.CENTIPEDES} == {(2048, 256)}
    assert {ppo(job) for job in (*run.EXPERIMENTS["ch5-frozen"], *run.FROZEN_JOBS)} == {(256, 32)}  # figure 5.6
    # the listed command is one a shell gives back as it was run (train-all freezes nothing: '')
    run.main(["--list", "cpu-frozen-c6-seeds"])
    listed = [line.split(": ", 1)[1] for line in capsys.readouterr().out.splitlines()]
    train_all = shlex.split(listed[0])
    assert train_all[train_all.index("--policy.frozen") + 1] == ""
    # the GPU job trains figure 5.6's five sets side by side, as the five jobs would one by one
    (sweep,) = run.EXPERIMENTS["ch5-frozen"]
    planned = run.command(sweep, "d", 1000, "full")
    assert planned[planned.index("--log-every") + 1] == "10"  # a row per 10 of its 39,062 updates
    swept = config_lib.from_args(config_lib.parser("x").parse_args(planned[2:]))
    alone = [
        config_lib.from_args(config_lib.parser("x").parse_args(run.command(j, "d", 1000, "full")[2:]))
        for j in run.FROZEN_JOBS
    ]
    sorted_sets = [dataclasses.replace(c.policy, frozen=tuple(sorted(c.policy.frozen))) for c in alone]
    assert [swept.lane(3 * i) for i in range(5)] == [
        dataclasses.replace(c, seeds=1, policy=p) for c, p in zip(alone, sorted_sets, strict=True)
    ]
    assert [run.frozen_lane(g) for g in run.FROZEN.values()][:2] == [
        "frozen-none",
        "frozen-decoder+embedding+messages+updater",
    ]


def test_only_picks_a_job_by_name_or_as_experiment_and_job(capsys):
    """snowflake-c20 stands in ch5-scaling and in ch5-node-type: its bare name picks both, EXP/JOB one."""

    def listed(*argv):
        assert run.main(["ch5-scaling", "ch5-node-type", "--list", *argv]) == 0
        return [line.split(":")[0] for line in capsys.readouterr().out.splitlines()]

    assert listed("--only", "snowflake-c20") == ["ch5-scaling/snowflake-c20", "ch5-node-type/snowflake-c20"]
    assert listed("--only", "ch5-node-type/snowflake-c20", "ch5-scaling/nervenet-c20") == [
        "ch5-scaling/nervenet-c20",
        "ch5-node-type/snowflake-c20",
    ]
    with pytest.raises(SystemExit):
        run.main(["ch5-scaling", "--only", "ch5-node-type/snowflake-c20", "snowflake-c21"])
    assert "--only: no job ch5-node-type/snowflake-c20, snowflake-c21 in ch5-scaling" in capsys.readouterr().err
    assert run.picked("ch5-node-type", "mlp-c6", None)
    assert not run.picked("ch5-scaling", "mlp-c6", ["ch5-node-type/mlp-c6"])


def test_the_device_script_only_lists_with_list(tmp_path):
    """`bench/gpu_experiments.sh ... --list` prints the jobs' commands in their order, as run.py
    does, and stops there: no card asked for, no pack or result folder written."""
    argv = ["ch6-topology", "ch5-node-type", "--only", "ch6-topology/smp-star", "ch5-node-type/snowflake-c20"]
    proc = subprocess.run(
        ["bash", "bench/gpu_experiments.sh", *argv, "--list"],
        check=False,
        cwd=ROOT,
        env={**os.environ, "OUT": str(tmp_path / "out")},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    listed = [line.split(":")[0] for line in proc.stdout.splitlines() if line.startswith("ch")]
    assert listed == ["ch6-topology/smp-star", "ch5-node-type/snowflake-c20"]
    assert not (tmp_path / "out").exists()


def test_unknown_experiment_is_named(capsys):
    with pytest.raises(SystemExit):
        run.main(["ch9-nothing"])
    assert "ch9-nothing" in capsys.readouterr().err


def _job(folder, status, seeds, policy_kl=True, first_seed=0, **record):
    """A job's results as run.py writes them; each seed's rows are (env steps, return, k): approx_kl
    and clip_fraction k, policy_kl 2k (a column that runs before it was logged lack)."""
    folder.mkdir(parents=True)
    for i, rows in enumerate(seeds, start=first_seed):
        header = "update,env_steps,mean_return,approx_kl,clip_fraction,mean_length,step_reward,entropy"
        lines = [header + (",policy_kl" if policy_kl else "")] + [
            f"{j},{s},{r},{k},{k},10,-1,80" + (f",{2 * k}" if policy_kl else "") for j, (s, r, k) in enumerate(rows)
        ]
        (folder / f"seed_{i}.csv").write_text("\n".join(lines) + "\n")
    meta = {
        "status": status,
        "command": "python train.py ...",
        "device": "test",
        "date": "2026-12-13",
        "train_wall_s": 1.0,
        "env_steps": seeds[0][-1][0],
        "planned_steps": 1000,
        **record,
    }
    (folder / "meta.json").write_text(json.dumps(meta))


def test_report_final_returns_by_hand(tmp_path):
    results = tmp_path / "results"
    # Steps 100..1000; the last 10% of 1000 steps keeps rows at >= 900: (900, 1000).
    rows = lambda a, b: [(s, 0.0, 0.5) for s in range(100, 900, 100)] + [(900, a, 0.1), (1000, b, 0.3)]  # noqa: E731
    _job(results / "ch5-scaling" / "snowflake-c20", "finished", [rows(10, 30), rows(50, 70), rows(30, 50)])
    resumes = ["checkpoint", run.PORTABLE_TD3, "checkpoint"]  # (a PPO job's record would not say so)
    calls = [{"env_steps": s} for s in (300, 600, 900, 1000)]  # call 3 began at 600 steps, from the export
    _job(results / "ch5-scaling" / "mlp-c20", "partial", [rows(100, 100)], resumes=resumes, calls=calls)
    assert report.Job(results / "ch5-scaling" / "mlp-c20").fresh_starts() == [600]
    early = [(s, s / 10, 0.1) for s in range(100, 600, 100)]  # partial at 500 steps: return 50 there
    _job(results / "ch5-minibatch" / "snowflake-c20-mb2048", "partial", [early, early])
    transfer = results / "ch5-scaling" / "snowflake-c20" / "eval-transfer"
    transfer.mkdir()
    table = [
        {"morphology": f"centipede_{n}", "mean_return": r, "standard_error": 5.0, "mean_length": 9.0}
        for n, r in ((6, 12.0), (20, 900.0))
    ]
    (transfer / "eval.json").write_text(json.dumps({"results": table}))
    job = report.Job(results / "ch5-scaling" / "snowflake-c20")
    mean, se, n = job.final("mean_return")
    # Per-seed means 20, 60, 40 -> mean 40, s.e. = std([20, 60, 40], ddof=1) / sqrt(3) = 20 / sqrt(3).
    assert n == 3 and mean == pytest.approx(40.0) and se == pytest.approx(20 / np.sqrt(3))
    assert job.final("approx_kl")[0] == pytest.approx(0.2)
    # a CSV is parsed once, and again once it changes (a collect unpacks newer rows over it)
    seed_0 = results / "ch5-scaling" / "snowflake-c20" / "seed_0.csv"
    kept = seed_0.read_text()
    seed_0.write_text(kept.replace("1000,30,", "1000,330,"))
    assert job.final("mean_return")[0] == pytest.approx(90.0)  # seed 0: 20 -> (10 + 330) / 2 = 170
    seed_0.write_text(kept)
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "| ch5-scaling/snowflake-c20 | finished |" in text
    assert "| ch5-scaling/nervenet-c6 | not run yet |" in text
    assert "| 4 | 2x from its checkpoint; 1x from its export, fresh environments, replay buffer emptied |" in text
    assert "| 1 s | — | one call |" in text  # a record without calls or resumes
    # s.e. of one seed is undefined: none shown; KL is Table 5.1's, policy_kl (2 x approx_kl here)
    assert "| 20 | 40 (12) | 100 *partial* | — | 0.400 (0.000) | 0.400 *partial* | — | 0.044 / 0.123 |" in text
    assert (tmp_path / "docs" / "media" / "results" / "fig5_7_c20.png").stat().st_size > 0
    # figure 5.8: the finished job's transfer table, not marked partial, and its plot
    assert "| centipede_6 | 12 (5), 9 steps |" in text and "| centipede_20 | 900 (5), 9 steps |" in text
    assert (tmp_path / "docs" / "media" / "results" / "fig5_8_transfer.png").stat().st_size > 0
    # the minibatch-2,048 job and the thesis's batch (ch5-scaling) compared where both have been: 500
    # steps (snowflake-c20's return is 0 there)
    assert "All at 500 env steps per seed" in text and "| episode return | 50.0 | 0.0 |" in text
    assert "| updates in 1e7 env steps | 305 | 4,882 |" in text
    assert "| Adam steps in 1e7 env steps | 48,800 | 390,560 |" in text
    assert "### Steps per update and policies on centipede_6" not in text  # no CPU run in these results
    assert ", per-type statistics |" not in text  # no ch5-node-type job: its orderings are not listed
    # no chapter 6 job has run: Table 6.1's rows stand with our cells empty and the thesis's beside them
    assert "| walker_3_main | — | — | 666 (134) | 176 (157) |" in text


def test_report_compares_the_cpu_batch_runs_at_their_common_steps(tmp_path):
    results = tmp_path / "results"
    cpu = results / report.CPU_BATCH
    a = "XLA_FLAGS=--x python train.py --preset mlp-centipede20 --ppo.num_envs 16 --ppo.rollout 128"
    b = "python train.py --preset nervenet-centipede20 --ppo.num_envs 1024 --ppo.rollout 32 --seeds 1"
    _job(cpu / "mlp-c6-b2048", "partial", [[(s, s / 100, 0.01) for s in range(100, 900, 100)]], command=a)
    nervenet = [[(s, -s / 100, 0.002) for s in range(200, 1200, 200)]]
    _job(cpu / "nervenet-c6-b2048", "finished", nervenet, policy_kl=False, command=b)  # logged before policy_kl
    text = report.report(results, tmp_path / "docs" / "results.md")
    # the columns as the commands set them, in CPU_BATCH_JOBS's order
    assert "| | MLP, 16 envs x 128 steps | NerveNet, 1,024 envs x 32 steps |" in text
    # common steps: 800 (the shorter run); the longer one's last update at or before it is at 800 too
    assert "All at 800 env steps per seed" in text and "| episode return | 8.0 | -8.0 |" in text
    assert "| steps per update | 2,048 | 32,768 |" in text
    assert "| policy KL per update, before to after (Table 5.1) | 0.0200 | — |" in text
    assert "| policy entropy (nats; 22.7 at the initial log-std 0) | 80.0 | 80.0 |" in text  # 16 actions
    assert f"- `{a}` (test, 1 s)" in text and f"- `{b}` (test, 1 s)" in text
    with pytest.raises(ValueError, match="sets no --ppo.rollout"):
        report.cpu_setting("python train.py --preset mlp-centipede20 --ppo.num_envs 16")
    assert (tmp_path / "docs" / "media" / "results" / "cpu_batch_c6_entropy.png").stat().st_size > 0


def test_report_adds_the_later_seeds_of_the_cpu_batch_runs(tmp_path):
    results = tmp_path / "results"
    more = _listed(report.CPU_BATCH_SEEDS)
    # seed 0's settings: the three policies at 64 environments x 8 steps, seeds 1 and 2 after it
    assert set(more) == {"mlp-c6-b512", "snowflake-c6-b512", "nervenet-c6-b512"}
    settings = (
        "--ppo.num_envs 64 --ppo.rollout 8 --ppo.minibatches 8 --ppo.obs_norm feature --seeds 2 --total_steps 1001472"
        " --seed 1"
    )
    assert all(settings in command for command in more.values())
    mlp = more["mlp-c6-b512"].replace("--seeds 2", "--seeds 1").replace(" --seed 1", "")
    snowflake = more["snowflake-c6-b512"].replace("--seeds 2", "--seeds 1").replace(" --seed 1", "")
    cpu, later = results / report.CPU_BATCH, results / report.CPU_BATCH_SEEDS
    _job(cpu / "mlp-c6-b512", "partial", [[(s, s / 100, 0.01) for s in range(512, 5120, 512)]], command=mlp)
    _job(cpu / "snowflake-c6-b512", "partial", [[(s, 1.0, 0.01) for s in range(512, 5120, 512)]], command=snowflake)
    # the MLP's seeds 1 and 2 reached seed 0's 4,608 steps and join it (returns 2x and 3x seed 0's);
    # Snowflake's, at 1,024, are listed under the table
    seeds = [[(s, k * s / 100, 0.01) for s in range(512, 5120, 512)] for k in (2, 3)]
    _job(later / "mlp-c6-b512", "partial", seeds, first_seed=1, command=more["mlp-c6-b512"])
    _job(later / "snowflake-c6-b512", "partial", [[(512, 1.0, 0.01), (1024, 1.0, 0.01)]] * 2, first_seed=1)
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "| | MLP, 64 envs x 8 steps | Snowflake, 64 envs x 8 steps |" in text and "| seeds | 3 | 1 |" in text
    # at 4,608 steps: seeds 46.08, 92.16, 138.24, mean 92.16; Snowflake 1.0
    assert "All at 4,608 env steps per seed" in text and "| episode return | 92.2 | 1.0 |" in text
    assert "*partial*, not yet in the table: seeds 1 and 2 of snowflake-c6-b512 at 1,024 of 1,000 env steps." in text


def _snowflake_obsnorm_section(text: str) -> str:
    """The report's section on Snowflake's observation statistics, pooled or per type."""
    section = text.split("pooled or per node type (Snowflake on centipede_6, 2-core CPU)")[1]
    return section.split("## Commands", maxsplit=1)[0]


def test_report_sets_the_per_type_normaliser_beside_the_pooled_mlp_at_their_common_steps(tmp_path):
    results = tmp_path / "results"
    listed = _listed(report.CPU_OBSNORM)
    assert list(listed) == ["mlp-c6-b512-node-type", "snowflake-c6-b512-node-type", "nervenet-c6-b512-node-type"]
    name, command = "mlp-c6-b512-node-type", listed["mlp-c6-b512-node-type"]
    assert "--ppo.obs_norm node_type --seeds 3" in command  # the pooled job's settings otherwise
    for kind in ("snowflake", "nervenet"):  # seed 0 alone
        assert "--ppo.obs_norm node_type --seeds 1" in listed[f"{kind}-c6-b512-node-type"]
    pooled = _listed(report.CPU_BATCH_SEEDS)["mlp-c6-b512"]
    assert "--ppo.obs_norm feature" in pooled
    rows = [[(s, 1.0, 0.01) for s in range(512, 5120, 512)]]
    _job(results / report.CPU_BATCH / "mlp-c6-b512", "partial", rows, command=pooled)
    per_type = [[(s, k, 0.01) for s in range(512, 3072, 512)] for k in (2.0, 4.0, 6.0)]
    _job(results / report.CPU_OBSNORM / name, "partial", per_type, command=command)
    text = report.report(results, tmp_path / "docs" / "results.md")
    section = text.split("### The observation statistics, pooled or per node type")[1].split("## Commands")[0]
    assert "| | pooled over all nodes | per node type |" in section and "| seeds | 1 | 3 |" in section
    # at the shorter run's 2,560 steps: 1.0 against the mean of 2, 4, 6
    assert "All at 2,560 env steps per seed" in section and "| episode return | 1.0 | 4.0 |" in section
    assert f"- `{command}` (test, 1 s)" in text
    assert "(Snowflake on centipede_6" not in text  # no Snowflake pair until both sides have run
    # Snowflake: seed 0 pooled (cpu-batch-c6) against seed 0 per type, a section and figure of its own
    pooled_rows, typed_rows = ([[(s, r, 0.01) for s in range(512, end, 512)]] for r, end in ((3.0, 2048), (5.0, 4096)))
    typed = listed["snowflake-c6-b512-node-type"]
    pooled = typed.replace("node_type", "feature")
    _job(results / report.CPU_BATCH / "snowflake-c6-b512", "partial", pooled_rows, command=pooled)
    _job(results / report.CPU_OBSNORM / "snowflake-c6-b512-node-type", "partial", typed_rows, command=typed)
    text = report.report(results, tmp_path / "docs" / "results.md")
    section = _snowflake_obsnorm_section(text)
    assert "All at 1,536 env steps per seed" in section and "| episode return | 3.0 | 5.0 |" in section
    assert (tmp_path / "docs" / "media" / "results" / "cpu_obsnorm_snowflake_return.png").stat().st_size > 0
    # seed 1 per type (cpu-obsnorm-c6-seeds, seed 0's command from seed 1): listed under the table
    # while it is short of seed 0's steps, in it once it has reached them
    later = _listed(report.CPU_OBSNORM_SEEDS)
    assert set(later) == {"snowflake-c6-b512-node-type", "nervenet-c6-b512-node-type"}
    seeded = typed.replace("--total_steps 1001472", "--total_steps 1001472 --seed 1")
    seeded = seeded.replace(report.CPU_OBSNORM + "/", report.CPU_OBSNORM_SEEDS + "/")
    assert later["snowflake-c6-b512-node-type"] == seeded
    seed_1 = results / report.CPU_OBSNORM_SEEDS / "snowflake-c6-b512-node-type"
    _job(seed_1, "partial", [[(512, 7.0, 0.01)]], first_seed=1, command=later["snowflake-c6-b512-node-type"])
    text = report.report(results, tmp_path / "docs" / "results.md")
    section = _snowflake_obsnorm_section(text)
    assert "| seeds | 1 | 1 |" in section and "| episode return | 3.0 | 5.0 |" in section
    assert "not yet in the table: per type: seed 1 of snowflake-c6-b512-node-type at 512 of" in section
    shutil.rmtree(seed_1)
    _job(seed_1, "partial", [[(s, 7.0, 0.01) for s in range(512, 4096, 512)]], first_seed=1)
    text = report.report(results, tmp_path / "docs" / "results.md")
    section = _snowflake_obsnorm_section(text)
    # seeds 5 and 7 per type at 1,536 steps: 6.0
    assert "| seeds | 1 | 2 |" in section and "| episode return | 3.0 | 6.0 |" in section
    # the orderings on the CPU, per type (no GPU job per type has run, so none in the GPU table): over
    # the last 10% of the 2,560 steps both reached, Snowflake's 5 and 7 against the MLP's 2, 4, 6
    claim = "Snowflake ≈ MLP on centipede_20" + report.PER_TYPE_CLAIM
    row = f"| {claim} | centipede_6 | snowflake-c6-b512-node-type 6.000 (1.000) ≈ mlp-c6-b512-node-type 4.000 (1.155) |"
    assert row in text and text.count(claim) == 1


def test_report_adds_the_third_per_type_seed_once_it_has_reached_the_others(tmp_path):
    results, name = tmp_path / "results", "snowflake-c6-b512-node-type"
    typed, seed_1, seed_2 = (
        _listed(report.CPU_OBSNORM),
        _listed(report.CPU_OBSNORM_SEEDS),
        _listed(report.CPU_OBSNORM_SEED_2),
    )
    assert set(seed_2) == set(seed_1) == {name, "nervenet-c6-b512-node-type"}
    # seed 1's command with seed 2 and its own folder
    assert seed_2[name] == seed_1[name].replace("--seed 1", "--seed 2").replace(
        report.CPU_OBSNORM_SEEDS + "/", report.CPU_OBSNORM_SEED_2 + "/"
    )
    pooled = [[(s, 3.0, 0.01) for s in range(512, 2048, 512)]]
    _job(
        results / report.CPU_BATCH / "snowflake-c6-b512",
        "partial",
        pooled,
        command=typed[name].replace("node_type", "feature"),
    )
    for seed, value, folder in ((0, 5.0, report.CPU_OBSNORM), (1, 7.0, report.CPU_OBSNORM_SEEDS)):
        rows = [[(s, value, 0.01) for s in range(512, 4096, 512)]]
        _job(results / folder / name, "partial", rows, first_seed=seed)
    section = _snowflake_obsnorm_section(report.report(results, tmp_path / "docs" / "results.md"))
    assert "its seed 1 from `cpu-obsnorm-c6-seeds` and its seed 2 from `cpu-obsnorm-c6-seed-2`" in section
    assert "| seeds | 1 | 2 |" in section and "| episode return | 3.0 | 6.0 |" in section
    # seed 2 short of the 3,584 steps of seeds 0 and 1: listed under the table, not in it
    _job(results / report.CPU_OBSNORM_SEED_2 / name, "partial", [[(512, 9.0, 0.01)]], first_seed=2)
    section = _snowflake_obsnorm_section(report.report(results, tmp_path / "docs" / "results.md"))
    assert "| seeds | 1 | 2 |" in section and "| episode return | 3.0 | 6.0 |" in section
    assert f"not yet in the table: per type: seed 2 of {name} at 512 of" in section
    # once there, in it: seeds 5, 7 and 9 at the pooled job's 1,536 steps
    shutil.rmtree(results / report.CPU_OBSNORM_SEED_2 / name)
    _job(
        results / report.CPU_OBSNORM_SEED_2 / name,
        "partial",
        [[(s, 9.0, 0.01) for s in range(512, 4096, 512)]],
        first_seed=2,
    )
    section = _snowflake_obsnorm_section(report.report(results, tmp_path / "docs" / "results.md"))
    assert "| seeds | 1 | 3 |" in section and "| episode return | 3.0 | 7.0 |" in section
    assert "not yet in the table" not in section


def test_report_sets_the_per_type_chapter_5_jobs_beside_the_pooled_ones_at_their_common_steps(tmp_path):
    results = tmp_path / "results"
    # the same twelve jobs, only the normaliser differs; the centipede_20 ones listed first
    pooled = {j.name: run.command(j, "d", 1000, "full") for j in run.EXPERIMENTS["ch5-scaling"]}
    typed = {j.name: run.command(j, "d", 1000, "full") for j in run.EXPERIMENTS["ch5-node-type"]}
    assert list(typed)[:3] == ["snowflake-c20", "mlp-c20", "nervenet-c20"] and set(typed) == set(pooled)
    for name, command in typed.items():
        assert "node_type" in command and [a if a != "node_type" else "feature" for a in command] == pooled[name]
    # a first call stopped in its start-up: a row of dashes, and no figure with only the pooled curve
    stopped = results / "ch5-node-type" / "snowflake-c20"
    stopped.mkdir(parents=True)
    meta = {"status": "partial", "command": "python train.py ...", "device": "test", "date": "2026-12-25"}
    (stopped / "meta.json").write_text(json.dumps({**meta, "train_wall_s": 1.0, "env_steps": 0, "planned_steps": 1000}))
    _job(results / "ch5-scaling" / "snowflake-c20", "finished", [[(s, 5.0, 0.01) for s in range(100, 1100, 100)]])
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "| snowflake-c20 | 0 *partial* | — | — | — | — |" in text
    assert "fig5_7_node_type_c20" not in text
    assert not (tmp_path / "docs" / "media" / "results" / "fig5_7_node_type_c20.png").exists()
    shutil.rmtree(stopped)
    shutil.rmtree(results / "ch5-scaling" / "snowflake-c20")
    # pooled MLP on centipede_20 at return 1 to 1,000 steps; per type at 2 and 4 (two seeds) to 500
    _job(results / "ch5-scaling" / "mlp-c20", "finished", [[(s, 1.0, 0.01) for s in range(100, 1100, 100)]])
    rows = lambda r: [(s, r, 0.02) for s in range(100, 600, 100)]  # noqa: E731
    _job(results / "ch5-node-type" / "mlp-c20", "partial", [rows(2.0), rows(4.0)])
    text = report.report(results, tmp_path / "docs" / "results.md")
    section = text.split("### Figure 5.7 with the observation statistics per node type")[1].split("\n### ")[0]
    # over the last 10% of the 500 steps both reached: 1.0 pooled, mean (s.e.) of 2 and 4 per type
    assert "| mlp-c20 | 500 *partial* | 1.000 | 3.000 (1.000) | 0.020 | 0.040 (0.000) |" in section
    assert "![centipede_20, per type](media/results/fig5_7_node_type_c20.png)" in section
    assert (tmp_path / "docs" / "media" / "results" / "fig5_7_node_type_c20.png").stat().st_size > 0
    assert "| ch5-node-type/mlp-c20 | partial |" in text and "| ch5-node-type/mlp-c6 | not run yet |" in text
    # the orderings table repeats chapter 5's claims on these jobs once one has run
    claim = "| MLP > NerveNet on centipede_20, per-type statistics | — | — | not tested yet: ch5-node-type/nervenet-c20"
    assert claim in text
    assert "| Snowflake ≈ MLP on centipede_20 | — | — | not tested yet: ch5-scaling/snowflake-c20" in text


def test_report_reads_figure_5_6_from_the_sweep_jobs_lanes(tmp_path):
    """The ch5-frozen job's results hold a folder per frozen set (run.py copies each lane's
    progress.csv to frozen-<groups>/seed_<n>.csv); the figure's table names each by the group it trains."""
    results = tmp_path / "results"
    job = results / "ch5-frozen" / "centipede_6-frozen-sets"
    rows = lambda r: [(s, r, 0.01) for s in range(100, 1100, 100)]  # noqa: E731
    _job(job / run.frozen_lane(run.FROZEN["train-updater"]), "partial", [rows(30.0), rows(50.0)])
    _job(job / run.frozen_lane(run.FROZEN["train-all"]), "partial", [rows(-5.0), rows(-15.0)])
    (job / "meta.json").write_text((job / "frozen-none" / "meta.json").read_text())
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "| ch5-frozen/centipede_6-frozen-sets | partial | 1,000 of 1,000 | 2 x 2 frozen sets |" in text
    # in FROZEN's order; each the mean (s.e.) over its two seeds: -5, -15 and 30, 50
    assert "| train-all | -10 (5) *partial* |\n| train-updater | 40 (10) *partial* |" in text
    ordering = "Here, at 1,000 of 1,000 env steps per seed (*partial*), best to worst: train-updater > train-all"
    assert ordering + "; train-updater ranks 1 of 2, train-all is the lowest." in text
    assert (tmp_path / "docs" / "media" / "results" / "fig5_6.png").stat().st_size > 0


def test_report_reads_figure_6_1_from_the_topology_sweeps_lanes_and_ch6_walkers_smp(tmp_path):
    """Figure 6.1's table: NerveNet's graphs from the sweep job's topology-<name> lanes, SMP's
    morphology graph from ch6-walker's SMP job, its star from a job of its own."""
    results = tmp_path / "results"
    rows = lambda r: [(s, r, 0.01) for s in range(100, 1100, 100)]  # noqa: E731
    sweep = results / "ch6-topology" / "nervenet-line-full"
    _job(sweep / "topology-line", "partial", [rows(30.0), rows(50.0)])
    _job(sweep / "topology-full", "partial", [rows(-5.0), rows(-15.0)])
    (sweep / "meta.json").write_text((sweep / "topology-line" / "meta.json").read_text())
    _job(results / "ch6-walker" / "smp", "finished", [rows(200.0)])
    _job(results / "ch6-topology" / "smp-star", "finished", [rows(100.0)])
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "| ch6-topology/nervenet-line-full | partial | 1,000 of 1,000 | 2 x 2 topologies |" in text
    table = text.split("### Topology ablation (figure 6.1)")[1].split("![")[0]
    for row in ("| smp-morphology | 200 |", "| smp-star | 100 |", "| nervenet-full | -10 (5) *partial* |"):
        assert row in table
    assert "| nervenet-line | 40 (10) *partial* |" in table and "nervenet-line-full" not in table
    assert "|\n\n![smp]" in text  # a blank line ends the table before its plot (else a row of it)
    assert (tmp_path / "docs" / "media" / "results" / "fig6_1_nervenet.png").stat().st_size > 0


def test_report_compares_the_walker_jobs_where_both_have_been(tmp_path):
    """Figure 6.4's table beside a partial job: each job's last 10% as it stands, and both again
    over the last 10% of the steps the shorter has reached."""
    results = tmp_path / "results"
    # Amorpheus: return s / 10 at 100..1000 steps; SMP partial at 500 steps with return 100.
    _job(results / "ch6-walker" / "amorpheus", "finished", [[(s, s / 10, 0.01) for s in range(100, 1100, 100)]])
    _job(results / "ch6-walker" / "smp", "partial", [[(s, 100.0, 0.01) for s in range(100, 600, 100)]])
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "the same, last 10% of the first 500 steps per seed |" in text
    # over 450..500 steps Amorpheus has the row at 500 alone: 50; over 900..1000, (90 + 100) / 2 = 95
    assert "| amorpheus | 95 | 50 |" in text and "| smp | 100 *partial* | 100 |" in text
    # the orderings table: one seed each, so no standard error and no verdict
    assert "| Amorpheus > SMP on walker++ | amorpheus 50 ? smp 100 | 500 | cannot tell (one seed) so far" in text
    assert "| MLP > NerveNet on centipede_20 | — | — | not tested yet: ch5-scaling/mlp-c20, " in text


def test_orderings_by_hand(tmp_path):
    # apart where the gap exceeds 2 x sqrt(se_a² + se_b²): 2 x sqrt(2) = 2.83 here, then 2 x sqrt(10) = 6.32
    assert report.order((10.0, 1.0), (5.0, 1.0)) == ">" and report.order((5.0, 1.0), (10.0, 1.0)) == "<"
    assert report.order((10.0, 3.0), (5.0, 1.0)) == "≈" and report.order((1.0, float("nan")), (9.0, 1.0)) == "?"
    # every CPU counterpart names a claim of the GPU table (a misspelt one would drop its row unseen)
    named = {claim for claim, *_ in report.CLAIMS}
    assert set(report.CPU_CLAIMS) <= named | {claim + report.PER_TYPE_CLAIM for claim in named}
    results = tmp_path / "results"
    rows = lambda *r: [[(s, x, 0.01) for s in range(100, 1100, 100)] for x in r]  # noqa: E731
    # Amorpheus 20, 22, 24 (mean 22, s.e. 1.15) over SMP 10, 11, 12 (11, 0.58): gap 11 > 2.58
    _job(results / "ch6-walker" / "amorpheus", "finished", rows(20.0, 22.0, 24.0))
    _job(results / "ch6-walker" / "smp", "finished", rows(10.0, 11.0, 12.0))
    # SMP's star 30, 31, 32 against its morphology (ch6-walker's SMP) 10, 11, 12: apart, where the thesis has ≈
    _job(results / "ch6-topology" / "smp-star", "partial", rows(30.0, 31.0, 32.0), planned_steps=4000)
    # MLP 10, 11, 12 under NerveNet's 20, 22, 24: reversed; Snowflake 11, 12, 13 ≈ the MLP (gap 1 against
    # 2 x sqrt(1/3 + 1/3) = 1.63); every job's policy_kl is 0.02, so Snowflake's is not below NerveNet's
    _job(results / "ch5-scaling" / "mlp-c20", "finished", rows(10.0, 11.0, 12.0))
    _job(results / "ch5-scaling" / "nervenet-c20", "finished", rows(20.0, 22.0, 24.0))
    _job(results / "ch5-scaling" / "snowflake-c20", "finished", rows(11.0, 12.0, 13.0))
    text = report.report(results, tmp_path / "docs" / "results.md")
    assert "| Amorpheus > SMP on walker++ | amorpheus 22 (1) > smp 11 (1) | 1,000 | holds |" in text
    verdict = "| smp-star 31 (1) > smp-morphology 11 (1) | 1,000 | apart so far (*partial*: 25% of the planned steps) |"
    assert verdict in text
    assert "| MLP > NerveNet on centipede_20 | mlp-c20 11 (1) < nervenet-c20 22 (1) | 1,000 | reversed |" in text
    assert "| Snowflake ≈ MLP on centipede_20 | snowflake-c20 12 (1) ≈ mlp-c20 11 (1) | 1,000 | holds |" in text
    kl = "| lower KL with Snowflake (c20) | snowflake-c20 0.020 (0.000) ≈ nervenet-c20 0.020 (0.000) |"
    assert kl + " 1,000 | not apart |" in text


def test_report_compares_the_cpu_frozen_set_runs(tmp_path):
    results = tmp_path / "results"
    cpu = results / report.CPU_FROZEN
    listed = {
        j.name.removeprefix("centipede_6-"): run.shown(run.command(j, "d", 1000, "full")) for j in run.FROZEN_JOBS
    }
    _job(
        cpu / "train-updater",
        "partial",
        [[(s, s / 10 if s != 1280 else np.nan, 0.01 if s < 1200 else 0.03) for s in range(128, 2560, 128)]],
        command=listed["train-updater"],
    )
    _job(
        cpu / "train-all", "partial", [[(s, -s / 10, 0.02) for s in range(256, 1536, 256)]], command=listed["train-all"]
    )
    # seeds 1 and 2 from run.py cpu-frozen-c6-seeds: train-all's past its seed 0's 1,280 steps join it
    # there; train-updater's, short of its 2,432, are listed under the table
    later = results / report.CPU_FROZEN_SEEDS
    more = _listed(report.CPU_FROZEN_SEEDS)
    assert "--seeds 2 --total_steps 1001472 --seed 1 " in more["train-all"]  # seed 0's planned steps
    seeds = [[(s, -s / 5 * k, 0.02) for s in range(256, 2048, 256)] for k in (1, 2)]  # returns 2x, 4x seed 0's
    _job(later / "train-all", "partial", seeds, first_seed=1, command=more["train-all"])
    _job(later / "train-updater", "partial", [[(128, 1.0, 0.01)]] * 2, first_seed=1, command=more["train-updater"])
    text = report.report(results, tmp_path / "docs" / "results.md")
    # columns in run.py's order (train-all first), compared at the shorter run's last update, 1,280
    assert "| | train-all | train-updater |" in text and "| seeds | 3 | 1 |" in text
    assert "| frozen (initial values kept) | none | encoder, embedding, messages, decoder |" in text
    # no train-updater episode ended in the update at 1,280 (return NaN): the row shows its last
    # return before, at 1,152, which is also the only one in the last 10% of the steps (1,152-1,280)
    # train-all at 1,280: seeds -128, -256 and -512, mean -298.7, s.e. sqrt(((-170.7)^2 + 42.7^2 +
    # 213.3^2) / 2 / 3) = 112.9 (its window, 1,152-1,280, holds only the update at 1,280)
    assert "All at 1,280 env steps per seed" in text and "| episode return | -298.7 | 115.2 |" in text
    assert "| episode return, mean of the last 10% of the steps | -298.7 (112.9) | 115.2 |" in text
    assert "*partial*, not yet in the table: seeds 1 and 2 of train-updater at 128 of 1,000 env steps." in text
    assert f"- `{more['train-all']}` (test, 1 s)" in text
    assert "| episode length (control steps) | 10.0 | 10.0 |" in text
    # clipped fraction at 1,280 and over 1,152 (0.01) and 1,280 (0.03)
    assert "| clipped fraction | 0.020 | 0.030 |" in text
    assert "| clipped fraction, mean of the last 10% of the steps | 0.020 (0.000) | 0.020 |" in text  # 3 seeds
    assert f"- `{listed['train-all']}` (test, 1 s)" in text
    with pytest.raises(ValueError, match="sets no --policy.frozen"):
        report.frozen_groups("python train.py --preset snowflake-centipede20")
    assert (tmp_path / "docs" / "media" / "results" / "cpu_frozen_c6_return.png").stat().st_size > 0


def _td3_job(folder: pathlib.Path, command: str, last: int, slopes: dict[int, float], status: str = "partial"):
    """A CPU TD3 job's results: per seed, return slope x steps and reward per step slope, to `last` steps."""
    folder.mkdir(parents=True)
    header = "update,env_steps,mean_return,mean_length,step_reward,critic_loss,actor_loss"  # TD3's: no entropy
    for seed, slope in slopes.items():
        rows = [f"{i},{s},{slope * s},{s / 100},{slope},1.5,-0.5" for i, s in enumerate(range(400, last + 1, 400))]
        (folder / f"seed_{seed}.csv").write_text("\n".join([header, *rows]) + "\n")
    meta = {"status": status, "command": command, "device": "2-core CPU", "date": "2026-12-18"}
    meta |= {"train_wall_s": 9.0, "env_steps": last, "planned_steps": 100_000}
    (folder / "meta.json").write_text(json.dumps(meta))


def _listed(experiment: str) -> dict[str, str]:
    return {j.name: run.shown(run.command(j, "d", j.total_steps, "full")) for j in run.CPU_EXPERIMENTS[experiment]}


def test_report_compares_the_cpu_topology_runs_by_policy(tmp_path):
    cpu = tmp_path / "results" / report.CPU_TOPOLOGY
    listed = _listed(report.CPU_TOPOLOGY)
    for name, slope, last in (("smp-line", 0.1, 2000), ("smp-morphology", 0.2, 1600), ("nervenet-full", 0.3, 800)):
        _td3_job(cpu / name, listed[name], last, {0: slope})
    text = report.report(tmp_path / "results", tmp_path / "docs" / "results.md")
    section = text.split("### Topology ablation on walker_7_main")[1].split("## Commands")[0]
    smp, nervenet = section.split("SMP:")[1].split("NerveNet:")
    # each policy's runs in run.py's order, compared at their own common steps: SMP at 1,600
    assert "All at 1,600 env steps per seed" in smp and "| | morphology | line |" in smp
    assert "| episode return | 320.0 | 160.0 |" in smp  # 0.2 and 0.1 x 1,600
    assert "| episode return, mean of the last 10% of the steps | 320.0 | 160.0 |" in smp  # only 1,600 in 1,440-1,600
    assert "| reward per step | 0.200 | 0.100 |" in smp and "entropy" not in section and "KL" not in section
    assert "All at 800 env steps per seed" in nervenet and "| episode return | 240.0 |" in nervenet
    assert f"- `{listed['smp-line']}` (2-core CPU, 9 s)" in text
    figures = tmp_path / "docs" / "media" / "results"
    assert (figures / "cpu_topology_smp_return.png").stat().st_size > 0
    assert not (figures / "cpu_topology_smp_entropy.png").exists()


def test_report_adds_the_seeds_run_again_to_their_job(tmp_path):
    """`run.py cpu-topology-walker-seeds` trains seeds 1 and 2 of each job; the report shows them
    with seed 0 of the job of the same name once they have reached its steps, and says how far they
    are until then."""
    results = tmp_path / "results"
    first, more = _listed(report.CPU_TOPOLOGY), _listed(report.CPU_TOPOLOGY_SEEDS)
    assert "--seed 1 " in more["smp-morphology"] and "--seeds 2 " in more["smp-morphology"]
    _td3_job(results / report.CPU_TOPOLOGY / "smp-morphology", first["smp-morphology"], 1200, {0: 0.2}, "finished")
    _td3_job(results / report.CPU_TOPOLOGY / "smp-line", first["smp-line"], 1600, {0: 0.1}, "finished")
    _td3_job(results / report.CPU_TOPOLOGY_SEEDS / "smp-morphology", more["smp-morphology"], 1200, {1: 0.1, 2: 0.3})
    _td3_job(results / report.CPU_TOPOLOGY_SEEDS / "smp-line", more["smp-line"], 800, {1: 0.5, 2: 0.5})
    text = report.report(results, tmp_path / "docs" / "results.md")
    smp = text.split("SMP:")[1].split("## Commands")[0]
    # the line's seeds 1 and 2 (800 steps) stay out: the table stands at the 1,200 all its columns reached
    assert "All at 1,200 env steps per seed" in smp and "| seeds | 3 | 1 |" in smp
    assert "*partial*, not yet in the table: seeds 1 and 2 of smp-line at 800 of 100,000 env steps." in smp
    # mean over the seeds' returns at 1,200: (0.2 + 0.1 + 0.3) / 3 x 1,200 = 240; the line's 0.1 x 1,200
    assert "| episode return | 240.0 | 120.0 |" in smp
    # the window (1,080-1,200) holds the update at 1,200: seeds 240, 120, 360; s.e. 120 / sqrt(3) = 69.3
    assert "| episode return, mean of the last 10% of the steps | 240.0 (69.3) | 120.0 |" in smp
    # seeds 1 and 2 at seed 0's steps but short of the plan: the merged job is partial
    assert "| status | partial, 1,200 steps | finished, 1,600 steps |" in smp
    assert f"- `{more['smp-morphology']}` (2-core CPU, 9 s)" in text


def test_report_compares_amorpheus_with_the_cpu_smp_run(tmp_path):
    """`run.py cpu-walker-amorpheus` beside cpu-topology-walker's SMP on the morphology graph (with
    its later seeds), at the steps both have reached."""
    results = tmp_path / "results"
    topology, more = _listed(report.CPU_TOPOLOGY), _listed(report.CPU_TOPOLOGY_SEEDS)
    amorpheus = _listed(report.CPU_WALKER)["amorpheus"]
    assert "--preset amorpheus-walker++ --morphologies walker_7_main" in amorpheus and "--seeds 3 " in amorpheus
    _td3_job(results / report.CPU_TOPOLOGY / "smp-morphology", topology["smp-morphology"], 2000, {0: 0.2}, "finished")
    _td3_job(results / report.CPU_TOPOLOGY_SEEDS / "smp-morphology", more["smp-morphology"], 2000, {1: 0.1, 2: 0.3})
    assert "### Amorpheus and SMP" not in report.report(results, tmp_path / "docs" / "results.md")
    _td3_job(results / report.CPU_WALKER / "amorpheus", amorpheus, 1200, {0: 0.4, 1: 0.5, 2: 0.6})
    text = report.report(results, tmp_path / "docs" / "results.md")
    section = text.split("### Amorpheus and SMP on walker_7_main")[1].split("## Commands")[0]
    assert "All at 1,200 env steps per seed" in section and "| | Amorpheus | SMP |" in section
    assert "| seeds | 3 | 3 |" in section
    assert "| episode return | 600.0 | 240.0 |" in section  # 0.5 and 0.2 (mean slope) x 1,200
    # windows 1,080-1,200: seeds 480/600/720 (s.e. 120 / sqrt(3)) and 240/120/360
    assert "| episode return, mean of the last 10% of the steps | 600.0 (69.3) | 240.0 (69.3) |" in section
    assert "| status | partial, 1,200 steps | partial, 2,000 steps |" in section
    assert f"- `{amorpheus}` (2-core CPU, 9 s)" in text
    assert (tmp_path / "docs" / "media" / "results" / "cpu_walker_return.png").stat().st_size > 0
    # the orderings' CPU table, over the same window: a gap of 360 against 2 x sqrt(2) x 69.3 = 196
    cpu_row = "| Amorpheus > SMP on walker++ | walker_7_main | amorpheus 600 (69) > smp-morphology 240 (69) | 1,200 |"
    assert cpu_row + " holds so far (*partial*: 1% of the planned steps) |" in text
    assert "| star ≈ morphology for SMP | walker_7_main |" not in text  # no star run: no row
    star = _listed(report.CPU_TOPOLOGY)["smp-star"]
    _td3_job(results / report.CPU_TOPOLOGY / "smp-star", star, 1200, {0: 0.6, 1: 0.7, 2: 0.8}, "finished")
    text = report.report(results, tmp_path / "docs" / "results.md")
    # star 720, 840, 960 at 1,200 (840, s.e. 69.3) against the morphology's 240 (69.3): apart
    star_row = "| star ≈ morphology for SMP | walker_7_main | smp-star 840 (69) > smp-morphology 240 (69) | 1,200 |"
    assert star_row + " apart so far (*partial*: 1% of the planned steps) |" in text  # SMP's seeds 1, 2: partial
    # the GPU table still says the GPU jobs have not run
    gpu_row = "| star ≈ morphology for SMP | — | — | not tested yet: ch6-topology/smp-star, ch6-topology/smp-morphology"
    assert gpu_row in text


def test_a_job_run_from_a_later_seed_names_its_seeds_so(tmp_path):
    """A one-seed job from --seed 2 keeps its progress in the run folder; its copy is seed_2.csv."""
    job = dataclasses.replace(run.CPU_EXPERIMENTS["cpu-topology-walker"][0], first_seed=2)
    assert run.command(job, tmp_path, 800, "full")[-6:-4] == ["--seed", "2"]
    assert run._seed_name(tmp_path / "progress.csv", tmp_path, job) == "seed_2"
    assert run._seed_name(tmp_path / "seed_3" / "progress.csv", tmp_path, job) == "seed_3"


def test_report_before_any_job_shows_the_thesis_columns(tmp_path):
    stale = tmp_path / "docs" / "media" / "results" / "fig5_7_c20.png"  # of a job since renamed
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"png")
    text = report.report(tmp_path / "results", tmp_path / "docs" / "results.md")
    assert not stale.exists()
    assert "No chapter 5 job has run yet" in text
    assert "| 6 | — | — | — | — | — | — | 0.021 / 0.115 |" in text  # Table 5.1's KL, MLP / GNN
    assert "| walker_6_main | — | — | 1171 (833) | 729 (136) |" in text
    assert "\n\n\n" not in text  # one blank line between blocks
    assert "The same orderings in the 2-core CPU runs" not in text  # none of them has run


def test_a_stopped_job_resumes_only_from_its_own_checkpoint(tmp_path):
    import jax.numpy as jnp  # noqa: PLC0415

    from amorph import checkpoint  # noqa: PLC0415

    job = run.EXPERIMENTS["ch5-scaling"][0]
    run_dir = tmp_path / job.name
    assert not run.resumable(job, run_dir, 1000, "smoke")  # nothing there
    argv = run.command(job, run_dir, 1000, "smoke")[2:]
    config = config_lib.from_args(config_lib.parser("x").parse_args(argv))
    config = dataclasses.replace(config, devices=1)  # as train.py writes it: the device count resolved
    checkpoint.write_config(run_dir, config)
    assert not run.resumable(job, run_dir, 1000, "smoke")  # a config, no checkpoint yet
    first, *others = checkpoint.seed_dirs(config, run_dir)  # three seeds, each its own folder
    for d in others:
        checkpoint.save(checkpoint.manager(d), 1, {"x": jnp.zeros(2)})
    assert not run.resumable(job, run_dir, 1000, "smoke")  # one seed has nothing to resume from
    checkpoint.save(checkpoint.manager(first), 1, {"x": jnp.zeros(2)})
    assert run.resumable(job, run_dir, 1000, "smoke")  # every seed's checkpoint
    assert run._resume_kind(run_dir) == "checkpoint"
    export = serialization.msgpack_serialize({"params": {"w": np.ones(2)}, "target": {"w": np.ones(2)}, "opt_state": 0})
    for d in (first, *others):  # a folder carried without its checkpoints: every seed's export
        shutil.rmtree(d / "checkpoints")
        (d / "portable").mkdir(parents=True)
        (d / "portable" / "1.msgpack").write_bytes(export)
    assert run.resumable(job, run_dir, 1000, "smoke")
    assert run._resume_kind(run_dir) == run.PORTABLE
    checkpoint.write_config(run_dir, dataclasses.replace(config, algo="td3"))  # its record names the lost buffer
    assert run._resume_kind(run_dir) == run.PORTABLE_TD3
    for d in (first, *others):  # what --pack carries for TD3: its record says what the export lacked
        (d / "portable" / "1.msgpack").write_bytes(checkpoint.lean_export(export))
    assert run._resume_kind(run_dir) == run.PORTABLE_LEAN
    checkpoint.write_config(run_dir, config)
    shutil.rmtree(first / "portable")  # exports of two seeds alone: train.py could not resume
    assert not run.resumable(job, run_dir, 1000, "smoke")
    (first / "portable").mkdir()
    (first / "portable" / "1.msgpack").write_bytes(b"")
    assert not run.resumable(job, run_dir, 2000, "smoke")  # another plan: start over
    assert not run.resumable(run.EXPERIMENTS["ch5-scaling"][1], run_dir, 1000, "smoke")


def test_pack_leaves_the_checkpoints_behind(tmp_path, monkeypatch):
    import tarfile  # noqa: PLC0415

    job = tmp_path / "runs/full/ch5-scaling/snowflake-c6/seed_0"
    left = ("checkpoints/20/state", "portable/3.msgpack", "tensorboard/events.out.tfevents.1", "learning_curve.png")
    for rel in (*left, "portable/20.msgpack", "progress.csv"):
        (job / rel).parent.mkdir(parents=True, exist_ok=True)
        (job / rel).write_text("x")
    # TD3's exports: a large one goes lean (no optimiser, no targets), a small one stays whole
    for job, size in (("amorpheus", 1000), ("smp", 3)):
        td3 = tmp_path / "runs/full/ch6-walker" / job
        (td3 / "seed_0/portable").mkdir(parents=True)
        (td3 / "config.json").write_text(json.dumps({"algo": "td3"}))
        w = np.ones(size)
        export = {"params": {"w": w}, "target": {"w": w}, "opt_state": {"mu": w}, "update": 4}
        (td3 / "seed_0/portable/4.msgpack").write_bytes(serialization.msgpack_serialize(export))
    small = len((tmp_path / "runs/full/ch6-walker/smp/seed_0/portable/4.msgpack").read_bytes())
    assert run.LEAN_ABOVE > 1_000_000  # an SMP export (about 0.9 MB a seed) is carried whole
    monkeypatch.setattr(run, "LEAN_ABOVE", small)
    run.pack(tmp_path / "runs.tgz", "full", runs=tmp_path / "runs")
    with tarfile.open(tmp_path / "runs.tgz") as tar:
        names = tar.getnames()
        lean, whole = (
            serialization.msgpack_restore(tar.extractfile(f"full/ch6-walker/{job}/seed_0/portable/4.msgpack").read())
            for job in ("amorpheus", "smp")
        )
    assert "full/ch5-scaling/snowflake-c6/seed_0/portable/20.msgpack" in names
    assert "full/ch5-scaling/snowflake-c6/seed_0/progress.csv" in names
    assert not [n for n in names if any(n.endswith(rel) for rel in left)]  # older exports stay too
    assert sorted(lean) == ["params", "update"] and lean["update"] == 4
    np.testing.assert_array_equal(lean["params"]["w"], np.ones(1000))
    assert sorted(whole) == ["opt_state", "params", "target", "update"]
    np.testing.assert_array_equal(whole["opt_state"]["mu"], np.ones(3))
    run.pack(tmp_path / "some.tgz", "full", runs=tmp_path / "runs", only=["amorpheus"])
    with tarfile.open(tmp_path / "some.tgz") as tar:
        assert [n.split("/")[2] for n in tar.getnames()] == ["amorpheus", "amorpheus"]


def test_the_carried_pack_leaves_out_jobs_finished_before_it(tmp_path, monkeypatch, capsys):
    """What a checkout carries needs only the jobs still to train. A job that finished in the call
    that packed a pack stays in it once (its final exports get committed); the next pack leaves it
    out, as it does a job whose results/ record (judged again here) says finished where the pack's
    says partial. The others are kept byte for byte."""
    import tarfile  # noqa: PLC0415

    monkeypatch.setattr(run, "ROOT", tmp_path)

    runs = tmp_path / "runs/full"
    for job in ("ch5-scaling/snowflake-c20", "ch6-walker/amorpheus"):
        (runs / job / "seed_0/portable").mkdir(parents=True)
        (runs / job / run.JOB_RECORD).write_text(json.dumps({"status": "partial"}))
        (runs / job / "seed_0/portable/7.msgpack").write_bytes(bytes(range(256)) * 4)
    # a job whose name starts like the finished one's stays (the match is on whole folders)
    (runs / "ch5-scaling/snowflake-c20-b32768").mkdir()
    (runs / "ch5-scaling/snowflake-c20-b32768/progress.csv").write_text("update\n1\n")
    resume = tmp_path / "resume.tgz"

    def collect():
        run.pack(tmp_path / "runs.tgz", "full", runs=tmp_path / "runs")
        assert run.main(["--carry-pack", str(tmp_path / "runs.tgz"), str(resume)]) == 0
        with tarfile.open(resume) as tar:
            export = "full/ch6-walker/amorpheus/seed_0/portable/7.msgpack"
            return sorted(tar.getnames()), tar.extractfile(export).read() if export in tar.getnames() else None

    everything = sorted(
        [
            f"full/{j}/{f}"
            for j in ("ch5-scaling/snowflake-c20", "ch6-walker/amorpheus")
            for f in ("job.json", "seed_0/portable/7.msgpack")
        ]
        + ["full/ch5-scaling/snowflake-c20-b32768/progress.csv"]
    )
    assert collect() == (everything, bytes(range(256)) * 4)  # the first pack: nothing held before
    (runs / "ch5-scaling/snowflake-c20" / run.JOB_RECORD).write_text(json.dumps({"status": "finished"}))
    assert collect()[0] == everything  # finished in this call: kept once
    capsys.readouterr()
    names, export = collect()  # finished before this pack: left out
    assert names == [n for n in everything if not n.startswith("full/ch5-scaling/snowflake-c20/")]
    assert export == bytes(range(256)) * 4
    assert "left out full/ch5-scaling/snowflake-c20 (finished before this pack)" in capsys.readouterr().out
    assert not (tmp_path / "resume.tgz.tmp").exists()
    shutil.rmtree(runs / "ch5-scaling/snowflake-c20")  # the next machine never gets it back
    results = tmp_path / "experiments/results/ch6-walker/amorpheus"
    results.mkdir(parents=True)
    (results / "meta.json").write_text(json.dumps({"status": "finished"}))
    assert collect()[0] == ["full/ch5-scaling/snowflake-c20-b32768/progress.csv"]


def test_a_parked_job_leaves_the_carried_pack_and_comes_back_from_git(tmp_path, monkeypatch, capsys):
    """--park takes a partial job's run folder out of experiments/resume.tgz (committed first, so
    that git keeps it); while parked the job is refused, and a pack that brings it back from a warm
    machine leaves it out again; --unpark restores its members byte for byte from that commit. A
    partial job whose run folder is simply missing is refused too, rather than started again."""
    import tarfile  # noqa: PLC0415

    monkeypatch.setattr(run, "ROOT", tmp_path)
    frozen, scaling = run.EXPERIMENTS["ch5-frozen"][0], run.EXPERIMENTS["ch5-scaling"][0]
    jobs = {f"ch5-frozen/{frozen.name}": bytes(range(256)) * 8, f"ch5-scaling/{scaling.name}": b"export"}
    runs = tmp_path / "experiments/runs"
    for job, export in jobs.items():
        (runs / "full" / job / "seed_0/portable").mkdir(parents=True)
        (runs / "full" / job / run.JOB_RECORD).write_text(json.dumps({"status": "partial", "env_steps": 2048}))
        (runs / "full" / job / "seed_0/portable/1.msgpack").write_bytes(export)
        (tmp_path / "experiments/results" / job).mkdir(parents=True)
        (tmp_path / "experiments/results" / job / "meta.json").write_text(
            json.dumps({"status": "partial", "env_steps": 2048})
        )
    resume = tmp_path / run.RESUME
    run.pack(resume, "full", runs=runs)

    def git(*args):
        subprocess.run(["git", "-C", str(tmp_path), *args], check=True, capture_output=True)

    def members():
        with tarfile.open(resume) as tar:
            return {m.name: tar.extractfile(m).read() for m in tar.getmembers() if m.isfile()}

    git("init", "-q")
    before = members()
    with pytest.raises(SystemExit, match="differs from its last commit"):
        run.main(["--park", f"ch5-frozen/{frozen.name}"])
    git("add", run.RESUME)
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "pack")
    with pytest.raises(SystemExit, match="not in experiments/resume.tgz: full/ch5-frozen/nothing"):
        run.main(["--park", "ch5-frozen/nothing"])
    assert run.main(["--park", f"ch5-frozen/{frozen.name}"]) == 0
    assert sorted(members()) == [n for n in sorted(before) if n.startswith("full/ch5-scaling/")]
    assert run.parked()[f"full/ch5-frozen/{frozen.name}"]["env_steps"] == 2048
    shutil.rmtree(runs / "full/ch5-frozen")  # a fresh machine, which unpacked the pack alone
    capsys.readouterr()
    monkeypatch.setattr(run, "run_job", lambda *a: pytest.fail("a stranded job started"))
    assert run.main(["ch5-frozen", "--only", frozen.name]) == 1
    assert f"not run: ch5-frozen/{frozen.name} is parked" in capsys.readouterr().out
    # a warm machine that still held it packs it back: the collect leaves it out
    (runs / "full" / f"ch5-frozen/{frozen.name}/seed_0").mkdir(parents=True)
    (runs / "full" / f"ch5-frozen/{frozen.name}" / run.JOB_RECORD).write_text(json.dumps({"status": "partial"}))
    run.pack(tmp_path / "runs.tgz", "full", runs=runs)
    assert run.main(["--carry-pack", str(tmp_path / "runs.tgz"), str(resume)]) == 0
    assert f"left out full/ch5-frozen/{frozen.name} (parked)" in capsys.readouterr().out
    assert all(n.startswith("full/ch5-scaling/") for n in members())
    shutil.rmtree(runs / "full/ch5-frozen")
    assert run.main(["--unpark", f"ch5-frozen/{frozen.name}"]) == 0
    assert members() == before and run.parked() == {}
    with pytest.raises(SystemExit, match="not parked"):
        run.main(["--unpark", f"ch5-frozen/{frozen.name}"])
    capsys.readouterr()
    assert run.main(["ch5-frozen", "--only", frozen.name]) == 1  # unparked, not unpacked: still not run
    assert f"its run folder experiments/runs/full/ch5-frozen/{frozen.name} is missing" in capsys.readouterr().out
    assert not list(tmp_path.rglob("*.tmp"))


@pytest.mark.parametrize("handles", [True, False])
def test_train_is_asked_to_stop_before_the_budget_ends(tmp_path, monkeypatch, handles):
    """SIGTERM STOP_GRACE_S before the end; a process that ignores it is killed at the end."""
    monkeypatch.setattr(run, "STOP_GRACE_S", 1.0)
    on_term = "lambda *a: (print('asked to stop', flush=True), sys.exit(0))" if handles else "signal.SIG_IGN"
    script = f"import signal, sys, time; signal.signal(signal.SIGTERM, {on_term}); time.sleep(60)"
    with open(tmp_path / "log", "w") as log:
        rc = run._train([sys.executable, "-c", script], log, budget=3.0)
    assert rc == ("stopped" if handles else "killed")
    assert ("asked to stop" in (tmp_path / "log").read_text()) == handles


def test_a_job_with_long_updates_is_asked_to_stop_earlier(tmp_path):
    """TD3's updates outlast STOP_GRACE_S: the grace covers the slowest update seen, by hand."""
    assert run.stop_grace(tmp_path) == run.STOP_GRACE_S  # nothing logged yet
    header = "update,env_steps,steps_per_s,mean_return\n"
    for seed, rate in ((0, 2000.0), (1, 1600.0)):  # 204,800 steps: 102.4 s and 128 s
        (tmp_path / f"seed_{seed}").mkdir()
        rows = f"1,204800,0.0,1\n2,409600,{rate},2\n3,614400,4096.0,3\n"
        (tmp_path / f"seed_{seed}" / "progress.csv").write_text(header + rows)
    assert run.stop_grace(tmp_path) == pytest.approx(1.1 * 128 + run.CHECKPOINT_S)
    (tmp_path / "seed_1" / "progress.csv").write_text(header + "1,32768,0.0,1\n2,65536,3276.8,2\n")
    assert run.stop_grace(tmp_path) == pytest.approx(1.1 * 102.4 + run.CHECKPOINT_S)
    (tmp_path / "seed_0" / "progress.csv").write_text(header + "1,32768,0.0,1\n2,65536,3276.8,2\n")
    assert run.stop_grace(tmp_path) == run.STOP_GRACE_S  # 10 s updates: the default


def test_parallel_jobs_run_at_once_each_with_its_share_of_gpu_memory(monkeypatch):
    spans = {}

    def fake_job(exp, job, args):
        start = time.monotonic()
        time.sleep(0.5)
        spans[job.name] = (start, time.monotonic())

    monkeypatch.setattr(run, "run_job", fake_job)
    monkeypatch.setattr(run, "_finished", lambda *a: False)
    assert run.main(["ch6-walker", "--parallel", "2", "--budget-s", "100"]) == 0
    (a0, a1), (b0, b1) = spans["amorpheus"], spans["smp"]
    assert a0 < b1 and b0 < a1  # the two jobs overlapped
    monkeypatch.delenv("XLA_PYTHON_CLIENT_MEM_FRACTION", raising=False)
    assert run.job_environment(2)["XLA_PYTHON_CLIENT_MEM_FRACTION"] == "0.450"
    assert "XLA_PYTHON_CLIENT_MEM_FRACTION" not in run.job_environment(1)
    with pytest.raises(SystemExit):
        run.main(["ch6-walker", "--parallel", "0"])


def test_a_job_that_starts_afresh_needs_room_for_its_first_compile(tmp_path, monkeypatch, capsys):
    """A fresh job compiles all its programs first (281 s cold on an H200): a budget that leaves
    260 s after the stop grace, enough for a resume's start-up, does not start one; 400 s does."""
    monkeypatch.setattr(run, "ROOT", tmp_path)
    monkeypatch.setattr(run, "_train", lambda *a, **k: pytest.fail("train.py started"))
    job = next(j for j in run.EXPERIMENTS["ch5-node-type"] if j.name == "mlp-c20")
    args = _run_args(None)
    args.deadline = time.time() + 350  # 350 - 90 = 260 < 300
    assert run.run_job("ch5-node-type", job, args) is None
    assert "less the 90 s kept for its slowest update and checkpoint, leave under the 300 s of a fresh start-up" in (
        capsys.readouterr().out
    )
    assert not run.run_folder("ch5-node-type", job, "full").exists()
    started = []
    monkeypatch.setattr(run, "_train", lambda *a, **k: started.append(a[0]) or 1)
    args.deadline = time.time() + 400
    run.run_job("ch5-node-type", job, args)
    assert started and "--ppo.obs_norm" in started[0]


def test_config_parsers_built_in_threads_at_once():
    """run.py --parallel builds train.py's parser in each job's thread (`resumable`); in a fresh
    interpreter, where no parser has been built yet, 8 at once all succeed (reading the fields'
    comments parsed the source in every thread and failed in some: CPython 3.11's ast)."""
    code = (
        "import concurrent.futures\n"
        "from amorph import config\n"
        "with concurrent.futures.ThreadPoolExecutor(8) as pool:\n"
        "    parsers = list(pool.map(lambda i: config.parser(str(i)), range(8)))\n"
        "assert all('--policy.topology' in p.format_help() for p in parsers)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], check=False, cwd=ROOT, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-2000:]


def _run_args(total_steps: int | None, stop_at_steps: int | None = None) -> argparse.Namespace:
    """What run.main passes run_job: a full-scale call, one job at a time, a call's budget."""
    return argparse.Namespace(
        scale="full",
        total_steps=total_steps,
        deadline=time.time() + 540,
        parallel=1,
        stop_at_steps=stop_at_steps,
        no_eval=False,
    )


def test_a_job_keeps_its_record_in_its_run_folder_across_calls(tmp_path, monkeypatch):
    """Each call's working tree may carry older results/ copies (a device re-sends the checkout):
    the job's record and log in its run folder decide how it goes on and add up over the calls."""
    monkeypatch.setattr(run, "ROOT", tmp_path)
    calls = []

    def fake_train(cmd, log, budget, env=None, grace=None):
        folder = tmp_path / cmd[cmd.index("--resume" if "--resume" in cmd else "--run-dir") + 1]
        calls.append(cmd)
        log.write(f"call {len(calls)}\n")
        for seed in range(run.SEEDS):
            csv = folder / f"seed_{seed}" / "progress.csv"
            csv.parent.mkdir(parents=True, exist_ok=True)
            rows = [f"{u},{u * 100},{50.0 if u > 1 else 0.0}" for u in range(1, 1 + 3 * len(calls))]
            csv.write_text("update,env_steps,steps_per_s\n" + "\n".join(rows) + "\n")
        return "stopped"

    monkeypatch.setattr(run, "_train", fake_train)
    monkeypatch.setattr(run, "_device", lambda: "card")
    monkeypatch.setattr(run, "resumable", lambda job, run_dir, steps, scale: (run_dir / "seed_0").is_dir())
    monkeypatch.setattr(run, "_resume_kind", lambda run_dir: "checkpoint")
    args = _run_args(None)
    job = run.EXPERIMENTS["ch5-scaling"][0]
    first = run.run_job("ch5-scaling", job, args)
    results = run.results_dir("ch5-scaling", job, "full")
    (results / "meta.json").write_text(json.dumps({**first, "status": "finished", "train_wall_s": 999.0}))
    (results / "train.log.gz").write_bytes(gzip.compress(b"an older run's log\n"))  # what a re-sent checkout holds
    second = run.run_job("ch5-scaling", job, args)
    assert "--run-dir" in calls[0] and "--resume" in calls[1]
    assert second["resumes"] == ["checkpoint"] and [c["env_steps"] for c in second["calls"]] == [300, 600]
    assert second["train_wall_s"] == pytest.approx(sum(c["wall_s"] for c in second["calls"]))
    assert gzip.decompress((results / "train.log.gz").read_bytes()) == b"call 1\ncall 2\n"
    assert json.loads((results / "meta.json").read_text()) == second and second["device"] == "card"


def test_a_one_seed_job_is_recorded_from_the_run_folders_own_progress(tmp_path, monkeypatch):
    """train.py writes a one-seed run's progress.csv in the run folder itself, not in seed_0/."""
    monkeypatch.setattr(run, "ROOT", tmp_path)

    def fake_train(cmd, log, budget, env=None, grace=None):
        folder = tmp_path / cmd[cmd.index("--run-dir") + 1]
        (folder / "progress.csv").write_text("update,env_steps,steps_per_s\n1,400,0\n2,800,40\n")
        return 0

    monkeypatch.setattr(run, "_train", fake_train)
    args = _run_args(800)
    job = run.CPU_EXPERIMENTS["cpu-topology-walker"][0]
    meta = run.run_job("cpu-topology-walker", job, args)
    assert meta["env_steps"] == 800 and meta["status"] == "finished"
    results = run.results_dir("cpu-topology-walker", job, "full")
    copy = (results / "seed_0.csv.gz").read_bytes()
    assert gzip.decompress(copy).endswith(b"2,800,40\n") and copy[4:8] == bytes(
        4
    )  # no time stamp: same text, same bytes
    assert report.Job(results).final("steps_per_s")[0] == 40.0  # the last 10%: the update at 800


def test_a_job_stopped_at_planned_steps_stays_partial(tmp_path, monkeypatch, capsys):
    """--stop-at-steps reaches train.py on a fresh and a resumed call; the job, short of its
    planned steps, stays partial (and resumable), and each call records where it was to stop."""
    monkeypatch.setattr(run, "ROOT", tmp_path)
    commands = []

    def fake_train(cmd, log, budget, env=None, grace=None):
        commands.append(cmd)
        folder = tmp_path / cmd[cmd.index("--resume" if "--resume" in cmd else "--run-dir") + 1]
        (folder / "progress.csv").write_text("update,env_steps,steps_per_s\n1,400,0\n")
        return 0

    monkeypatch.setattr(run, "_train", fake_train)
    monkeypatch.setattr(run, "resumable", lambda job, run_dir, steps, scale: True)
    monkeypatch.setattr(run, "_resume_kind", lambda run_dir: "checkpoint")
    args = _run_args(800, stop_at_steps=400)
    job = run.CPU_EXPERIMENTS["cpu-topology-walker"][0]
    assert run.run_job("cpu-topology-walker", job, args)["status"] == "partial"
    meta = run.run_job("cpu-topology-walker", job, args)
    assert "--resume" in commands[1] and all(c[-2:] == ["--stop-at-steps", "400"] for c in commands)
    assert meta["status"] == "partial" and [c["stop_at_steps"] for c in meta["calls"]] == [400, 400]
    assert "--stop-at-steps" not in meta["command"]  # the job's plan is unchanged
    with pytest.raises(SystemExit):
        run.main(["cpu-topology-walker", "--stop-at-steps", "0"])
    assert "--stop-at-steps must be positive, got 0" in capsys.readouterr().err


def test_a_budget_too_short_for_a_start_up_and_an_update_runs_nothing(tmp_path, monkeypatch, capsys):
    """A resumed TD3 job keeps 1.1 x its slowest update + 30 s for its stop; a budget that leaves
    less than a start-up before that would stop train.py before it trains (two empty calls of the
    fifty-fourth attempt): the job is not run, and its folder and record stay as they were."""
    monkeypatch.setattr(run, "ROOT", tmp_path)
    monkeypatch.setattr(run, "_train", lambda *a, **k: pytest.fail("train.py started"))
    monkeypatch.setattr(run, "resumable", lambda *a: True)
    job = run.EXPERIMENTS["ch6-walker"][0]
    run_dir = run.run_folder("ch6-walker", job, "full")
    for seed in range(run.SEEDS):  # 204,800-step updates at 1,600 steps/s: 128 s, so 170.8 s kept
        (run_dir / f"seed_{seed}").mkdir(parents=True)
        (run_dir / f"seed_{seed}" / "progress.csv").write_text(
            "update,env_steps,steps_per_s\n1,204800,0.0\n2,409600,1600.0\n"
        )
    record = {"status": "partial", "planned_steps": 10_000_000, "calls": [], "resumes": []}
    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    args = _run_args(None)
    args.deadline = time.time() + 195  # 195 - 170.8 < 120
    assert run.run_job("ch6-walker", job, args) is None
    assert "not run: 195 s of budget, less the 171 s kept" in capsys.readouterr().out
    assert json.loads((run_dir / run.JOB_RECORD).read_text()) == record
    assert not (run_dir / "train.log").exists() and not run.results_dir("ch6-walker", job, "full").exists()
    monkeypatch.setattr(run, "run_job", lambda *a: None)  # run.main counts it as not started
    monkeypatch.setattr(run, "_finished", lambda *a: False)
    assert run.main(["ch6-walker", "--only", "amorpheus", "--budget-s", "195"]) == 0
    assert "budget spent with 1 job(s) not started" in capsys.readouterr().out


def test_a_job_is_finished_at_the_whole_update_short_of_its_planned_steps(tmp_path, monkeypatch):
    """The learners run planned // steps-per-update updates (1e7 at 2,048 an update ends at
    9,998,336): a train.py that exits 0 there has finished, one stopped there by the budget has
    not, and `--eval` judges a record written under the older rule (partial) again."""
    monkeypatch.setattr(run, "ROOT", tmp_path)
    rcs = [0, "stopped"]

    def fake_train(cmd, log, budget, env=None, grace=None):
        folder = tmp_path / cmd[cmd.index("--run-dir") + 1]
        (folder / "progress.csv").write_text("update,env_steps,steps_per_s\n1,300,0\n2,600,40\n3,900,40\n")
        return rcs.pop(0)

    monkeypatch.setattr(run, "_train", fake_train)
    job = run.CPU_EXPERIMENTS["cpu-topology-walker"][0]
    meta = run.run_job("cpu-topology-walker", job, _run_args(1000))
    assert (meta["status"], meta["end_steps"], meta["env_steps"]) == ("finished", 900, 900)
    assert run.run_job("cpu-topology-walker", job, _run_args(1000))["status"] == "partial"
    csv = tmp_path / "log.csv"
    csv.write_text("update,env_steps\n4882,9998336\n")
    assert run._reached([csv], 10_000_000) == (9_998_336, 9_998_336) and run._reached([csv], 100)[1] == 2048
    assert run._reached([tmp_path / "none.csv"], 500) == (0, 500)  # no update logged yet

    exp, job, run_dir = _walker_run_folder(tmp_path, monkeypatch, 1000)  # update 2 at 1,000: its end
    record = {"status": "partial", "planned_steps": 1100, "env_steps": 1000, "train_exit": 0, "evals": {}}
    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    monkeypatch.setattr(run, "_evaluate", lambda *a: {})
    assert run.main([exp, "--only", job.name, "--eval"]) == 0
    assert json.loads((run_dir / run.JOB_RECORD).read_text())["status"] == "finished"


def test_a_job_stopped_after_its_last_update_goes_straight_to_its_tables(tmp_path, monkeypatch):
    """A budget's stop that came once every seed had logged its last update (the call that took
    the walker job to update 48, fifty-sixth attempt) leaves the job partial; the next call does
    not start train.py (a restore is a start-up for nothing), finishes the job and runs its tables,
    and adds neither a call nor a resume to the record. A stop short of the end still trains."""
    exp, job, run_dir = _walker_run_folder(tmp_path, monkeypatch, 1000)  # update 2 at 1,000: its end
    call = {"date": "2026-12-22", "device": "card", "wall_s": 400.0, "env_steps": 1000}
    record = {"status": "partial", "train_exit": "stopped", "calls": [call], "resumes": ["checkpoint"]}
    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    (run_dir / "train.log").write_text("update 2\n")
    monkeypatch.setattr(run, "resumable", lambda *a: True)
    monkeypatch.setattr(run, "_train", lambda *a, **k: pytest.fail("train.py started"))
    tables = []
    monkeypatch.setattr(run, "_evaluate", lambda job, seeds, results, args: tables.append(seeds) or {})
    meta = run.run_job(exp, job, _run_args(1100))
    assert (meta["status"], meta["train_exit"], meta["env_steps"]) == ("finished", 0, 1000)
    assert meta["calls"] == [call] and meta["resumes"] == ["checkpoint"] and meta["train_wall_s"] == 400.0
    log = run.results_dir(exp, job, "full") / "train.log.gz"
    assert len(tables) == 1 and gzip.decompress(log.read_bytes()) == b"update 2\n"
    assert json.loads((run.results_dir(exp, job, "full") / "meta.json").read_text()) == meta
    # --no-eval: finished all the same, its tables left to a later --eval
    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    meta = run.run_job(exp, job, argparse.Namespace(**{**vars(_run_args(1100)), "no_eval": True}))
    assert meta["status"] == "finished" and meta["evals"] == {} and len(tables) == 1
    with pytest.raises(SystemExit):
        run.main([exp, "--eval", "--no-eval"])

    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    started = []
    monkeypatch.setattr(run, "_train", lambda cmd, *a, **k: started.append(cmd) or "stopped")
    monkeypatch.setattr(run, "_resume_kind", lambda run_dir: "checkpoint")
    assert run.run_job(exp, job, _run_args(1500))["status"] == "partial"  # its end: update 3
    assert "--resume" in started[0]


def _walker_run_folder(tmp_path, monkeypatch, steps: int):
    """The ch6-walker job's run folder under a temporary root, its seeds logged to `steps` env steps."""
    monkeypatch.setattr(run, "ROOT", tmp_path)
    monkeypatch.setattr(run, "_device", lambda: "card")
    exp, job = "ch6-walker", run.EXPERIMENTS["ch6-walker"][0]
    run_dir = tmp_path / "experiments/runs/full" / exp / job.name
    for seed in range(run.SEEDS):
        (run_dir / f"seed_{seed}").mkdir(parents=True)
        (run_dir / f"seed_{seed}" / "progress.csv").write_text(f"update,env_steps,steps_per_s\n1,100,0\n2,{steps},50\n")
    return exp, job, run_dir


def test_eval_of_a_partial_job_is_kept_and_marked_with_its_steps(tmp_path, monkeypatch):
    """`run.py --eval` runs a job's tables on its run folder as it stands; the record keeps the
    steps the policies had, a later partial call keeps the tables, and the report marks them."""
    exp, job, run_dir = _walker_run_folder(tmp_path, monkeypatch, 200)
    record = {"status": "partial", "planned_steps": 1000, "evals": {}, "calls": []}
    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    seen = []

    def fake_eval(cmd, **kwargs):
        seen.append(cmd)
        out = kwargs["cwd"] / cmd[cmd.index("--out") + 1]  # eval.py runs in the root, given relative paths
        assert not pathlib.Path(cmd[2]).is_absolute()
        out.mkdir(parents=True, exist_ok=True)
        split = cmd[cmd.index("--split") + 1]  # Table 6.1's test robots, then the training robots
        rows = [{"morphology": "walker_3_main", "mean_return": 120.0, "standard_error": 7.0}]
        if split == "train":  # two robots, per-seed returns for the mean row (episodes of 10 and 20 steps)
            returns = {"walker_2_main": [[100.0, 200.0], [300.0], [200.0]], "walker_4_main": [[50.0], [100.0], [350.0]]}
            rows = [
                {"morphology": r, "mean_return": 9.0, "standard_error": 1.0, "mean_length": n, "per_run_returns": x}
                for (r, x), n in zip(returns.items(), (10.0, 20.0), strict=True)
            ]
        (out / "eval.json").write_text(json.dumps({"results": rows}))
        return argparse.Namespace(returncode=0, stdout="table\n", stderr="")

    monkeypatch.setattr(run.subprocess, "run", fake_eval)
    assert run.main([exp, "--only", job.name, "--eval"]) == 0
    assert [c[c.index("--split") + 1] for c in seen] == ["test", "train"]
    assert all(c[c.index("--episodes") + 1] == "100" for c in seen)
    meta = json.loads((run_dir / run.JOB_RECORD).read_text())
    assert set(meta["evals"]) == {"zero-shot", "train-robots"}
    assert meta["evals"]["zero-shot"]["env_steps"] == 200 and meta["evals"]["zero-shot"]["exit"] == 0
    results = run.results_dir(exp, job, "full")
    assert json.loads((results / "meta.json").read_text()) == meta
    # a quicker table: fewer episodes, passed to eval.py and recorded beside the table
    assert run.main([exp, "--only", job.name, "--eval", "--eval-episodes", "5"]) == 0
    assert seen[2][seen[2].index("--episodes") + 1] == "5"
    meta = json.loads((run_dir / run.JOB_RECORD).read_text())
    assert meta["evals"]["zero-shot"]["episodes"] == 5
    with pytest.raises(SystemExit):
        run.main([exp, "--eval", "--eval-episodes", "0"])
    # beside other jobs on the GPU (--parallel), eval.py preallocates its share of the memory as they do
    monkeypatch.delenv("XLA_PYTHON_CLIENT_MEM_FRACTION", raising=False)
    envs_seen = []
    monkeypatch.setattr(run.subprocess, "run", lambda cmd, **k: envs_seen.append(k["env"]) or fake_eval(cmd, **k))
    assert run.main([exp, "--only", job.name, "--eval", "--parallel", "3"]) == 0
    assert [e.get("XLA_PYTHON_CLIENT_MEM_FRACTION") for e in envs_seen] == ["0.300", "0.300"]
    monkeypatch.setattr(run.subprocess, "run", fake_eval)

    # the report: marked partial, with the steps the policies had
    meta.update(command="python train.py ...", device="card", date="2026-12-17", train_wall_s=1.0, env_steps=200)
    (results / "meta.json").write_text(json.dumps(meta))
    for seed in range(run.SEEDS):
        (results / f"seed_{seed}.csv").write_text("update,env_steps,mean_return\n1,100,10\n2,200,20\n")
    text = report.report(tmp_path / "experiments/results", tmp_path / "docs" / "results.md")
    assert "| walker_3_main | 120 (7) *partial* |" in text
    assert "| training robot | amorpheus |" in text and "| walker_2_main | 9.000 (1.000), 10 steps *partial* |" in text
    # per seed, the mean over the two robots: 100, 200, 275 -> 191.7, s.e. std([100, 200, 275]) / sqrt(3) = 50.7
    assert "| mean of the robots | 192 (51), 15 steps *partial* |" in text
    note = "*partial*: amorpheus: policies at 200 of 1,000 env steps per seed, 5 episodes per seed and robot, evaluated"
    assert note in text

    # a later call that leaves the job partial keeps the table
    def fake_train(cmd, log, budget, env=None, grace=None):
        for seed in range(run.SEEDS):
            csv = "update,env_steps,steps_per_s\n1,100,0\n2,200,50\n3,300,50\n"
            (run_dir / f"seed_{seed}" / "progress.csv").write_text(csv)
        return "stopped"

    monkeypatch.setattr(run, "_train", fake_train)
    monkeypatch.setattr(run, "resumable", lambda *a: True)
    monkeypatch.setattr(run, "_resume_kind", lambda run_dir: "checkpoint")
    args = _run_args(1000)
    later = run.run_job(exp, job, args)
    assert later["status"] == "partial" and later["evals"]["zero-shot"]["env_steps"] == 200
    # a run folder packed before the table was made (its record without it) keeps it too, from results/
    (run_dir / run.JOB_RECORD).write_text(json.dumps({**later, "evals": {}}))
    assert run.run_job(exp, job, args)["evals"]["zero-shot"]["env_steps"] == 200


def test_a_failed_eval_leaves_the_earlier_tables_record(tmp_path, monkeypatch):
    """An eval table that fails or runs out of time leaves the record of the table made earlier
    (whose eval.json results/ still holds), noting the failure; with no earlier table it stands."""
    exp, job, run_dir = _walker_run_folder(tmp_path, monkeypatch, 250)
    good = {
        "exit": 0,
        "wall_s": 9.0,
        "args": [],
        "device": "card",
        "date": "2026-12-19",
        "env_steps": 200,
        "episodes": 5,
    }
    record = {"status": "partial", "planned_steps": 1000, "evals": {"zero-shot": good}, "calls": []}
    (run_dir / run.JOB_RECORD).write_text(json.dumps(record))
    results = run.results_dir(exp, job, "full")
    results.mkdir(parents=True)
    (results / "meta.json").write_text(json.dumps(record))

    def out_of_time(cmd, **kwargs):
        raise run.subprocess.TimeoutExpired(cmd, kwargs["timeout"])

    monkeypatch.setattr(run.subprocess, "run", out_of_time)
    assert run.main([exp, "--only", job.name, "--eval"]) == 0
    kept = json.loads((run_dir / run.JOB_RECORD).read_text())["evals"]["zero-shot"]
    assert {k: kept[k] for k in good} == good
    assert kept["failed_later"]["exit"] == "timeout" and kept["failed_later"]["env_steps"] == 250
    # the same where the run folder's record lacks the table (packed before it was made): results/ has it
    (run_dir / run.JOB_RECORD).write_text(json.dumps({**record, "evals": {}}))
    assert run.main([exp, "--only", job.name, "--eval"]) == 0
    assert json.loads((run_dir / run.JOB_RECORD).read_text())["evals"]["zero-shot"]["exit"] == 0
    # a table that exits with an error: its log goes beside the earlier table's, which stays
    table = results / "eval-zero-shot"
    table.mkdir()
    (table / "eval.log").write_text("the earlier table")
    monkeypatch.setattr(run.subprocess, "run", lambda cmd, **kw: run.subprocess.CompletedProcess(cmd, 1, "", "boom"))
    assert run.main([exp, "--only", job.name, "--eval"]) == 0
    kept = json.loads((run_dir / run.JOB_RECORD).read_text())["evals"]["zero-shot"]
    assert kept["exit"] == 0 and kept["failed_later"]["exit"] == 1
    assert (table / "eval.log").read_text() == "the earlier table"
    assert (table / "eval-failed.log").read_text() == "boom"
    assert run._merge_evals({}, {"t": {"exit": 1}}) == {"t": {"exit": 1}}  # nothing earlier: the failure stands


def test_an_eval_cell_shows_the_episode_length_where_the_table_has_it():
    row = {"morphology": "walker_3_main", "mean_return": 188.1, "standard_error": 9.7}
    assert report._eval_cell(row, partial=False) == "188 (10)"  # a table from before lengths were kept
    assert report._eval_cell({**row, "mean_length": 117.4}, partial=True) == "188 (10), 117 steps *partial*"


def test_moving_mean_by_hand():
    # window 2 of 4 values; the first value has only itself before it
    np.testing.assert_allclose(report.moving_mean(np.array([1.0, 2.0, 3.0, 4.0]), 0.5), [1.0, 1.5, 2.5, 3.5])
    # under one value's worth: the curve as it is
    np.testing.assert_allclose(report.moving_mean(np.array([5.0, -1.0]), 0.05), [5.0, -1.0])


def test_the_h100_comparison_steps_the_chapter_5_jobs_batch():
    """bench/gpu_open_points.sh measures the environment alone for issue 4's 60% comparison: at the
    ch5-scaling Snowflake job's batch (its seeds x environments) and morphology, in its physics."""
    script = (ROOT / "bench" / "gpu_open_points.sh").read_text().replace("\\\n", " ")
    line = next(x for x in script.splitlines() if "env_throughput.py" in x and not x.startswith("#"))
    argv = shlex.split(line.split("env_throughput.py", 1)[1].split("2>&1")[0])
    flags = dict(zip(argv[::2], argv[1::2], strict=True))
    (job,) = [j for j in run.EXPERIMENTS["ch5-scaling"] if j.name == "snowflake-c20"]
    theirs = config_lib.from_args(config_lib.parser("x").parse_args(run.command(job, "d", 1, "full")[2:]))
    assert int(flags["--batch"]) == theirs.ppo.num_envs * theirs.seeds == 768
    assert [flags["--sets"]] == list(theirs.morphologies)
    assert flags["--physics"] == theirs.physics
