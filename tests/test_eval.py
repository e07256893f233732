"""eval.py: zero-shot tables on training, unseen and user morphologies; aggregation; errors."""

import dataclasses
import json
import os
import pathlib
import shutil
import sys

import jax
import numpy as np
import pytest
from conftest import cached_env, tiny_config
from test_envs import USER_XML

import eval as evaluate
import train
from amorph import rollout
from amorph.config import Config
from amorph.models import GraphSpec, PolicyConfig, make_policy
from envs.morphology import NODE_TYPES

TINY = tiny_config()
ARGS = ["--episodes", "3", "--episode-length", "20"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("eval_runs")
    for seed in (0, 1):
        train.run(dataclasses.replace(TINY, seed=seed), root / f"seed{seed}", resume=False)
    (root / "robot.xml").write_text(USER_XML)
    return root


def test_aggregate_by_hand():
    # One run: mean 2, s.e. std([1, 2, 3], ddof=1) / sqrt(3) = 1 / sqrt(3).
    mean, se = evaluate.aggregate([np.array([1.0, 2.0, 3.0])])
    assert mean == 2.0 and se == pytest.approx(1 / np.sqrt(3))
    # Two runs: per-run means 2 and 5 -> mean 3.5, s.e. std([2, 5], ddof=1) / sqrt(2) = 1.5.
    mean, se = evaluate.aggregate([np.array([1.0, 2.0, 3.0]), np.array([4.0, 6.0])])
    assert mean == 3.5 and se == pytest.approx(1.5)


def test_zero_shot_table_on_seen_unseen_and_user_robots(runs, capsys):
    out = runs / "table"
    programs = len(evaluate._PROGRAMS)
    code = evaluate.main(
        [
            str(runs / "seed0"),
            str(runs / "seed1"),
            "--morphologies",
            "cheetah_2_back,cheetah_2_front",
            "--xml",
            str(runs / "robot.xml"),
            "--out",
            str(out),
            *ARGS,
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "cheetah_2_front" in printed and "robot" in printed
    results = json.loads((out / "eval.json").read_text())["results"]
    assert [r["morphology"] for r in results] == ["robot", "cheetah_2_back", "cheetah_2_front"]
    for row in results:
        per_run = [np.asarray(r) for r in row["per_run_returns"]]
        assert len(per_run) == 2 and all(len(r) == 3 and np.isfinite(r).all() for r in per_run)
        means = [r.mean() for r in per_run]
        assert row["mean_return"] == pytest.approx(np.mean(means))
        assert row["standard_error"] == pytest.approx(np.std(means, ddof=1) / np.sqrt(2))
        lengths = np.asarray(row["per_run_lengths"])
        assert lengths.shape == (2, 3) and ((lengths >= 1) & (lengths <= 20)).all()  # within --episode-length
        assert row["mean_length"] == pytest.approx(lengths.mean())
    assert (out / "eval.csv").read_text().count("\n") == 4
    # The two seeds shared one compiled rollout per morphology.
    assert len(evaluate._PROGRAMS) - programs == 3


def test_errors_exit_non_zero_and_name_the_problem(runs, tmp_path, capsys):
    cases = [
        ([str(tmp_path / "missing"), "--morphologies", "cheetah_2_back"], "no config.json"),
        ([str(runs / "seed0"), "--morphologies", "cheetah_9_full"], "unknown morphology 'cheetah_9_full'"),
        ([str(runs / "seed0"), "--morphologies", "cheetah_7_full"], "trained for 2 nodes"),
    ]
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody>")
    cases.append(([str(runs / "seed0"), "--xml", str(broken)], "MuJoCo cannot load"))
    emptied = tmp_path / "no_checkpoint"
    shutil.copytree(runs / "seed0", emptied)
    shutil.rmtree(emptied / "checkpoints")
    shutil.rmtree(emptied / "portable")
    cases.append(([str(emptied), "--morphologies", "cheetah_2_back"], "no complete checkpoint (or portable export)"))
    corrupt = tmp_path / "corrupt"
    shutil.copytree(runs / "seed0", corrupt)
    (corrupt / "config.json").write_text('{"policy": {"kind": "mlp"')  # cut off mid-write by hand
    cases.append(([str(corrupt), "--morphologies", "cheetah_2_back"], "corrupt or incompatible config"))
    smp = tmp_path / "smp"  # only the config: the child count is checked before any checkpoint is read
    smp.mkdir()
    config = Config(morphologies=("cheetah_2_back",), policy=PolicyConfig(kind="smp", max_children=2))
    (smp / "config.json").write_text(config.to_json())
    cases.append(([str(smp), "--morphologies", "humanoid_2d_9_full"], "this SMP model was built for at most 2"))
    for argv, message in cases:
        assert evaluate.main([*argv, *ARGS]) == 1
        assert message in capsys.readouterr().err


def test_a_run_folder_without_checkpoints_evaluates_from_its_portable_export(runs, tmp_path):
    # What comes back from a GPU machine: the run folder with its portable exports only. Its table
    # must equal the one read from the whole checkpoint (the same parameters and normaliser).
    tables = []
    for kept, dropped in (("checkpoints", "portable"), ("portable", "checkpoints")):
        run = tmp_path / f"only_{kept}"
        shutil.copytree(runs / "seed0", run)
        shutil.rmtree(run / dropped)
        assert evaluate.main([str(run), "--morphologies", "cheetah_2_back", "--out", str(run / "eval"), *ARGS]) == 0
        tables.append(json.loads((run / "eval" / "eval.json").read_text())["results"])
    assert tables[0][0]["per_run_returns"] == tables[1][0]["per_run_returns"]


def _gl_or_skip():
    import mujoco  # noqa: PLC0415

    try:
        with mujoco.Renderer(mujoco.MjModel.from_xml_string("<mujoco><worldbody/></mujoco>"), 8, 8):
            pass
    except Exception as err:  # noqa: BLE001 (any GL failure means: no offscreen backend here)
        pytest.skip(f"no offscreen GL backend (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {err}")


def test_video_and_attention_maps(runs, tmp_path):
    _gl_or_skip()
    config = dataclasses.replace(TINY, policy=PolicyConfig(kind="transformer", topology="none", d_model=16))
    train.run(config, tmp_path / "transformer", resume=False, max_updates=1)
    video, attention = tmp_path / "pics" / "walk.mp4", tmp_path / "pics" / "attention.png"
    argv = [str(tmp_path / "transformer"), "--morphologies", "cheetah_2_back,cheetah_3_front", "--out", str(tmp_path)]
    argv += ["--video", str(video), "--attention", str(attention), "--video-steps", "12", *ARGS]
    assert evaluate.main(argv) == 0
    import imageio.v2 as imageio  # noqa: PLC0415

    with imageio.get_reader(video) as reader:
        count, first = reader.count_frames(), reader.get_data(0)
    assert count >= 2 and first.shape == (288, 384, 3)
    assert first.std() > 5  # a scene, not a blank frame
    assert attention.stat().st_size > 10_000
    # An MLP policy has no attention to plot: a clear error and a non-zero exit.
    argv = [str(runs / "seed0"), "--morphologies", "cheetah_2_back", "--attention", str(tmp_path / "a.png"), *ARGS]
    assert evaluate.main(argv) == 1


def test_rollout_stops_early_with_the_returns_of_the_whole_horizon():
    """The evaluation rollout without a record stops when every first episode is over; its returns
    and lengths equal those of the rollout that steps the whole horizon (with a record)."""
    env = cached_env(["hopper_3"], num_envs=4, episode_length=40)
    policy = make_policy(PolicyConfig(kind="mlp", hidden=16), GraphSpec.from_env(env))
    params = policy.init(jax.random.PRNGKey(0), jax.jit(env.reset)(jax.random.PRNGKey(1)).obs)
    key, steps = jax.random.PRNGKey(2), 60  # more steps than an episode: the scan runs on after

    def same(obs):
        return obs

    early, lengths, none = rollout.first_episodes(env, policy, params, same, key, steps, deterministic=False)
    whole, whole_lengths, alive = rollout.first_episodes(
        env, policy, params, same, key, steps, deterministic=False, record=lambda s, e, a, r: a
    )
    assert none is None
    np.testing.assert_allclose(early, whole, rtol=1e-5)  # two compiled programs: float32 rounding
    alive = np.asarray(alive)
    assert alive[-1].sum() == 0  # every first episode ended within the horizon
    assert (alive.sum(0) < 40).any(), alive.sum(0)  # some ended by falling, before the episode length
    # An episode's length counts the control steps it was alive for, the one that ended it included.
    np.testing.assert_array_equal(whole_lengths, alive.sum(0))
    np.testing.assert_array_equal(lengths, whole_lengths)


def test_normaliser_scale_reports_each_node_types_own_statistics_on_another_robot(runs):
    """bench/normaliser_scale.py on a robot the run did not train on: one row per (type, feature)
    of that robot's nodes, each beside its own type's statistics (mean 0, sd 1 for a type never
    seen), the share at the clip a fraction."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "bench"))
    import normaliser_scale  # noqa: PLC0415

    robot = str(runs / "robot.xml")  # a root and a hinge of type "joint", which the cheetah run never saw
    rows = normaliser_scale.scales(str(runs / "seed0"), [robot], 2, 10, 0)
    _, env, _, _, policy_input = evaluate.policy_for(runs / "seed0", [robot], 2, 10)
    norm = policy_input.args[0]
    types = {NODE_TYPES[t] for t in env.morphologies[0].node_types}
    assert {r["type"] for r in rows} == types and len(rows) == len(types) * env.feature_size
    for r in rows:
        t = NODE_TYPES.index(r["type"])
        assert r["norm_mean"] == pytest.approx(float(norm.mean[t, r["feature"]]), abs=1e-6)
        assert r["norm_sd"] == pytest.approx(float(np.sqrt(norm.var[t, r["feature"]] + 1e-8)), rel=1e-5)
        assert 0.0 <= r["at_clip"] <= 1.0
    unseen = [r for r in rows if float(norm.count[NODE_TYPES.index(r["type"])]) == 0]
    assert unseen and all(r["norm_mean"] == 0.0 and r["norm_sd"] == pytest.approx(1.0) for r in unseen)


def test_seeds_stepped_together_equal_each_seed_evaluated_alone(runs):
    # eval.py on a GPU steps the seeds of one experiment in one vmapped rollout per morphology; each seed's
    # returns and lengths must be those of the seed evaluated by itself. They are other programs (a
    # batched matmul in place of one), so float32 rounding differs; over 20 steps of contact physics
    # it grows to about 1e-4 of returns of order 1 under pooled statistics, and to about 2e-3 under
    # the default per-type ones, which scale a near-constant feature up (after these runs' 64
    # steps, the thigh's x offset from the root has sd 0.011 and is divided by it) and its rounding
    # with it.
    folders = [runs / "seed0", runs / "seed1"]
    together = evaluate.evaluate_runs(folders, ["cheetah_2_back", "cheetah_2_front"], 3, False, 20, 0, together=True)
    for folder, table in zip(folders, together, strict=True):
        alone = evaluate.evaluate_run(folder, ["cheetah_2_back", "cheetah_2_front"], 3, False, 20, 0)
        assert list(table) == list(alone) == ["cheetah_2_back", "cheetah_2_front"]
        for name, (returns, lengths) in alone.items():
            np.testing.assert_allclose(table[name][0], returns, rtol=5e-3, atol=5e-3)
            np.testing.assert_array_equal(table[name][1], lengths)
    # The seeds differ, so the test compares two policies, not one twice.
    assert not np.allclose(together[0]["cheetah_2_back"][0], together[1]["cheetah_2_back"][0])
    # --seeds-together asks for the same from the command line (the default on a CPU is alone).
    out = runs / "together"
    argv = [*map(str, folders), "--morphologies", "cheetah_2_back,cheetah_2_front", "--out", str(out)]
    assert evaluate.main([*argv, "--seeds-together", *ARGS]) == 0
    rows = json.loads((out / "eval.json").read_text())["results"]
    for row in rows:
        for table, returns in zip(together, row["per_run_returns"], strict=True):
            np.testing.assert_array_equal(np.float32(returns), table[row["morphology"]][0])


def test_physics_flag_evaluates_a_run_under_other_solver_settings(runs, capsys):
    """--physics replaces the solver settings the run trained with (the original's here) for the
    evaluation only, is recorded in eval.json, and names its choices when given an unknown one."""
    original = evaluate.policy_for(runs / "seed0", ["cheetah_2_back"], 3, 20)[1]
    fast = evaluate.policy_for(runs / "seed0", ["cheetah_2_back"], 3, 20, "fast")[1]
    assert original.robots[0].model.opt.iterations > 4 and fast.robots[0].model.opt.iterations == 4
    assert fast.robots[0].model.opt.ls_iterations == 8
    out = runs / "fast"
    argv = [str(runs / "seed0"), "--morphologies", "cheetah_2_back", "--out", str(out), "--physics", "fast"]
    assert evaluate.main([*argv, *ARGS]) == 0
    meta = json.loads((out / "eval.json").read_text())
    assert meta["physics"] == "fast" and np.isfinite(meta["results"][0]["per_run_returns"]).all()
    with pytest.raises(SystemExit):
        evaluate.main([*argv[:-1], "faster", *ARGS])
    assert "invalid choice: 'faster'" in capsys.readouterr().err
