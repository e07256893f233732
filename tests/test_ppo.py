"""PPO: GAE, the clipped objective, the normaliser, config errors, checkpoints and exact resume."""

import csv
import dataclasses
import gc
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import types

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import _CACHE, tiny_config
from flax import serialization

import amorph.xla_flags
import train
from amorph import checkpoint
from amorph import logging as logging_lib
from amorph.algos.common import episode_metrics
from amorph.algos.ppo import (
    PPOConfig,
    clipped_surrogate,
    compute_gae,
    flattened,
    gaussian_kl,
    gaussian_logp,
    normalized,
)
from amorph.config import Config, flags, from_args, parser
from amorph.logging import RunLogger
from amorph.logging import line as progress_line
from amorph.models import PolicyConfig
from amorph.normalizer import Normalizer
from envs.batch import GraphObs


def test_gae_matches_a_python_loop_with_truncation_and_termination():
    rng = np.random.default_rng(0)
    t, b, gamma, lam = 7, 3, 0.9, 0.8
    reward, value = rng.normal(size=(t, b)), rng.normal(size=(t, b))
    final_value, last_value = rng.normal(size=(t, b)), rng.normal(size=b)
    done, trunc = np.zeros((t, b)), np.zeros((t, b))
    done[2, 0] = 1  # terminated: no bootstrap
    done[4, 1] = trunc[4, 1] = 1  # truncated: bootstrap from the final observation's value
    adv, ret = compute_gae(*(jnp.asarray(x) for x in (reward, value, done, trunc, final_value, last_value)), gamma, lam)
    expected = np.zeros((t, b))
    for j in range(b):
        running = 0.0
        for i in reversed(range(t)):
            if done[i, j]:
                boot, running = (final_value[i, j] if trunc[i, j] else 0.0), 0.0
            else:
                boot = value[i + 1, j] if i + 1 < t else last_value[j]
            delta = reward[i, j] + gamma * boot - value[i, j]
            running = delta + gamma * lam * running
            expected[i, j] = running
    np.testing.assert_allclose(adv, expected, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(ret, expected + value, rtol=1e-5, atol=1e-6)


def test_clipped_surrogate_by_hand():
    # eps 0.2: min(0.5*1, 0.8*1) = 0.5; min(-1, -1) = -1; min(1.5*2, 1.2*2) = 2.4; mean 1.9 / 3.
    value = clipped_surrogate(jnp.array([0.5, 1.0, 1.5]), jnp.array([1.0, -1.0, 2.0]), 0.2)
    np.testing.assert_allclose(float(value), 1.9 / 3, rtol=1e-6)


def test_gaussian_logp_by_hand_and_masked():
    # N(0.5 | mean 0, std e^0.1): -0.5 (0.5 / e^0.1)^2 - 0.1 - 0.5 log(2 pi); the masked node adds nothing.
    logp = gaussian_logp(jnp.array([[0.5, 9.0]]), jnp.zeros((1, 2)), jnp.full((1, 2), 0.1), jnp.array([[True, False]]))
    expected = -0.5 * (0.5 / np.exp(0.1)) ** 2 - 0.1 - 0.5 * np.log(2 * np.pi)
    np.testing.assert_allclose(float(logp[0]), expected, rtol=1e-6)


def test_gaussian_kl_by_hand_and_masked():
    # KL(N(0, 1) || N(1, 2^2)) = log 2 + (1 + 1) / (2 * 4) - 1/2; a masked node adds nothing.
    p_mean, p_log_std = jnp.array([[0.0, 5.0]]), jnp.array([[0.0, 1.0]])
    q_mean, q_log_std = jnp.array([[1.0, -5.0]]), jnp.array([[np.log(2.0), 0.0]])
    kl = gaussian_kl(p_mean, p_log_std, q_mean, q_log_std, jnp.array([[True, False]]))
    np.testing.assert_allclose(float(kl[0]), np.log(2.0) + 2 / 8 - 0.5, rtol=1e-6)
    assert float(gaussian_kl(p_mean, p_log_std, p_mean, p_log_std, jnp.ones((1, 2), bool))[0]) == 0.0


def test_episode_metrics_by_hand():
    """Per morphology: finished episodes, their mean return and length, the mean reward per step."""
    env = types.SimpleNamespace(morphologies=["a", "b"], morph_id=np.array([0, 0, 1]))
    done = jnp.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])  # [T=3, B=3]
    final_return = jnp.array([[10.0, 7.0, 7.0], [7.0, 20.0, 7.0], [30.0, 7.0, 7.0]])
    final_length = jnp.array([[4.0, 9.0, 9.0], [9.0, 8.0, 9.0], [2.0, 9.0, 9.0]])
    reward = jnp.arange(9.0).reshape(3, 3)
    m = episode_metrics(env, done, final_return, final_length, reward)
    np.testing.assert_allclose(m["episodes"], [3.0, 0.0])
    np.testing.assert_allclose(m["episode_return"], [20.0, 0.0])  # (10 + 20 + 30) / 3; none ended in b
    np.testing.assert_allclose(m["episode_length"], [14 / 3, 0.0])  # (4 + 8 + 2) / 3
    np.testing.assert_allclose(m["step_reward"], [(0 + 1 + 3 + 4 + 6 + 7) / 6, (2 + 5 + 8) / 3])


def test_a_resumed_log_takes_an_older_csv_into_its_columns(tmp_path):
    """A run resumed by a newer version whose CSV has more columns: old rows kept (new columns
    empty), rows after the restored update dropped, new rows in the new layout."""
    (tmp_path / "progress.csv").write_text(
        "update,env_steps,steps_per_s,mean_return,step_reward,return/a,policy_loss\n"
        "1,10,0.0,-5.0,-1.0,-5.0,0.1\n2,20,9.0,-4.0,-1.0,-4.0,0.2\n3,30,9.0,-3.0,-1.0,-3.0,0.3\n"
    )
    logger = RunLogger(tmp_path, ["a"], resume=True, losses=("policy_loss",), shown=(), echo=False, from_update=2)
    one = jnp.ones(1)
    logger.log(
        3,
        30,
        {
            "episode_return": -2.0 * one,
            "episode_length": 7.0 * one,
            "episodes": one,
            "step_reward": -one,
            "policy_loss": 0.5,
        },
    )
    rows = list(csv.DictReader((tmp_path / "progress.csv").open()))
    assert [r["update"] for r in rows] == ["1", "2", "3"] and rows[0]["mean_return"] == "-5.0"
    assert rows[1]["length/a"] == "nan" and float(rows[2]["length/a"]) == 7.0 == float(rows[2]["mean_length"])
    assert rows[1]["episodes/a"] == "nan" and float(rows[2]["episodes/a"]) == 1.0 == float(rows[2]["episodes"])
    assert list(rows[2])[-2:] == ["episodes", "episodes/a"]  # last: older logs keep their columns' places
    assert logger.plot().stat().st_size > 0


def test_normalizer_ignores_padded_nodes():
    rng = np.random.default_rng(1)
    real = [rng.normal(2.0, 3.0, size=(5, 4)), rng.normal(-1.0, 0.5, size=(3, 4))]
    nodes = np.full((2, 6, 4), 1e3, np.float32)  # padding holds garbage
    mask = np.zeros((2, 6), bool)
    for i, r in enumerate(real):
        nodes[i, : len(r)], mask[i, : len(r)] = r, True
    norm = Normalizer.create(4).update(jnp.asarray(nodes[:1]), jnp.asarray(mask[:1]))
    norm = norm.update(jnp.asarray(nodes[1:]), jnp.asarray(mask[1:]))
    stacked = np.concatenate(real)
    np.testing.assert_allclose(norm.mean, stacked.mean(0), rtol=1e-5)
    np.testing.assert_allclose(norm.var, stacked.var(0), rtol=1e-4)
    assert float(norm.count) == 8
    out = norm(jnp.asarray(nodes), jnp.asarray(mask))
    np.testing.assert_array_equal(np.asarray(out)[~mask], 0.0)


def test_normalizer_per_node_type_by_hand():
    """Each node folds into and is scaled by its own type's statistics, padding never counts, two
    batches merge to the statistics of both, and a type never seen keeps mean 0 and variance 1."""
    rng = np.random.default_rng(2)
    nodes = rng.normal(size=(2, 5, 3)).astype(np.float32)
    nodes[1, 3:] = 1e3  # padding holds garbage
    mask = np.array([[1, 1, 1, 1, 1], [1, 1, 1, 0, 0]], bool)
    types = np.array([[0, 2, 2, 2, 0], [0, 2, 2, 0, 0]], np.int32)
    norm = Normalizer.create(3, groups=4)
    for row in (slice(0, 1), slice(1, 2)):
        norm = norm.update(jnp.asarray(nodes[row]), jnp.asarray(mask[row]), groups=jnp.asarray(types[row]))
    for t, n in ((0, 3), (2, 5)):
        real = nodes[mask & (types == t)]
        assert len(real) == n and float(norm.count[t]) == n
        np.testing.assert_allclose(norm.mean[t], real.mean(0), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(norm.var[t], real.var(0), rtol=1e-4)
    for t in (1, 3):
        assert float(norm.count[t]) == 0
        np.testing.assert_array_equal(norm.mean[t], 0.0) and np.testing.assert_array_equal(norm.var[t], 1.0)
    out = np.asarray(norm(jnp.asarray(nodes), jnp.asarray(mask), 5.0, jnp.asarray(types)))
    want = (nodes[0, 1] - np.asarray(norm.mean[2])) / np.sqrt(np.asarray(norm.var[2]) + 1e-8)
    np.testing.assert_allclose(out[0, 1], np.clip(want, -5, 5), rtol=1e-5)
    np.testing.assert_array_equal(out[~mask], 0.0)
    with pytest.raises(ValueError, match="node's type"):
        norm(jnp.asarray(nodes), jnp.asarray(mask))


def test_policy_input_reads_the_types_of_the_batch_it_acts_on():
    """normalized() picks each node's type from the acting batch's table by morphology id, so a
    policy acting zero-shot on other robots scales their nodes by their own types' statistics."""
    norm = Normalizer(
        jnp.asarray([[0.0, 0.0], [10.0, 10.0]]), jnp.asarray([[1.0, 1.0], [4.0, 4.0]]), jnp.asarray([1.0, 1.0])
    )
    obs = GraphObs(jnp.full((2, 2, 2), 10.0), jnp.ones((2, 2), bool), jnp.asarray([1, 0]))
    table = jnp.asarray([[0, 0], [1, 0]])  # morphology 1's first node is of type 1
    out = np.asarray(normalized(norm, 5.0, table, obs).nodes)
    np.testing.assert_allclose(out[0, 0], 0.0, atol=1e-6)  # type 1: (10 - 10) / 2
    np.testing.assert_allclose(out[[0, 1, 1], [1, 0, 1]], 5.0)  # type 0: (10 - 0) / 1, clipped


def test_a_saved_config_that_predates_obs_norm_runs_pooled_statistics():
    """Runs saved before ppo.obs_norm existed pooled the statistics: their config.json resumes so
    (PPOConfig.SAVED_BEFORE); a new run takes per-type statistics."""
    saved = json.loads(Config().to_json())
    del saved["ppo"]["obs_norm"]
    assert Config.from_json(json.dumps(saved)).ppo.obs_norm == "feature"
    assert Config().ppo.obs_norm == "node_type"
    with pytest.raises(ValueError, match="ppo.obs_norm"):
        PPOConfig(obs_norm="per_node")


def test_config_errors_name_the_field():
    with pytest.raises(ValueError, match="ppo.clip"):
        PPOConfig(clip=1.5)
    with pytest.raises(ValueError, match="ppo.minibatches"):
        PPOConfig(minibatches=0)
    with pytest.raises(ValueError, match="total_steps"):
        Config(total_steps=0)
    with pytest.raises(ValueError, match="--ppo.lr"):
        from_args(parser("t").parse_args(["--ppo.lr", "fast"]))
    with pytest.raises(ValueError, match="policy.kind"):
        from_args(parser("t").parse_args(["--policy.kind", "gnn"]))
    with pytest.raises(ValueError, match="reset_pool"):
        from_args(parser("t").parse_args(["--reset_pool", "-2"]))
    assert from_args(parser("t").parse_args(["--reset_pool", "0"])).reset_pool == 0
    config = from_args(parser("t").parse_args(["--ppo.lr", "1e-4", "--morphologies", "walker_2_main,hopper_3"]))
    assert config.ppo.lr == 1e-4 and config.morphologies == ("walker_2_main", "hopper_3")
    assert Config.from_json(config.to_json()) == config
    assert from_args(parser("t").parse_args(["--reset_pool", "none", "--policy.squash", "false"])).reset_pool is None


def test_resume_refuses_config_flags_by_name(tmp_path, capsys):
    """--resume runs on the saved config; a flag that would change it is an error, not ignored."""
    with pytest.raises(SystemExit, match=r"--total_steps, --ppo.lr would change"):
        train.main(["--resume", str(tmp_path), "--total_steps", "512", "--ppo.lr", "1e-3"])
    with pytest.raises(SystemExit, match=r"--preset would change"):
        train.main(["--resume", str(tmp_path), "--preset", "mlp-centipede20"])


def test_help_documents_every_field():
    """--help gives each field its note, type and default (the note is the field's source comment)."""
    text = parser("t").format_help()
    for flag, _, note in flags(Config):
        assert note, f"{flag} has no comment in its dataclass"
        assert f"--{flag}" in text
    assert "Adam learning rate" in text and "(float; default: 0.0003)" in " ".join(text.split())


TINY = tiny_config()
ROOT = pathlib.Path(__file__).resolve().parent.parent


def test_stop_and_resume_is_bit_identical(tmp_path):
    """Two updates in one go equal one update, a stop, and a resume from the checkpoint."""
    straight = train.run(TINY, tmp_path / "straight", resume=False)
    train.run(TINY, tmp_path / "split", resume=False, max_updates=1)
    assert checkpoint.manager(tmp_path / "split").latest_step() == 1
    train.kept.cache_clear()  # resume as a new process would: the learner built and its update compiled anew
    resumed = train.run(checkpoint.read_config(tmp_path / "split"), tmp_path / "split", resume=True)
    assert int(resumed.update) == int(straight.update) == 2
    for a, b in zip(jax.tree.leaves(straight.params), jax.tree.leaves(resumed.params), strict=True):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(jax.tree.leaves(straight.normalizer), jax.tree.leaves(resumed.normalizer), strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(straight.key, resumed.key)
    assert (tmp_path / "split" / "progress.csv").read_text().count("\n") == 3  # header + 2 updates
    assert (tmp_path / "split" / "learning_curve.png").stat().st_size > 0
    assert any((tmp_path / "split" / "tensorboard").iterdir())
    # The checkpoint restores the same actions.
    learner = train.build(TINY)
    restored = checkpoint.restore(checkpoint.manager(tmp_path / "straight"), learner.init(jax.random.PRNGKey(9)))
    obs = restored.env_state.obs
    a1, _ = learner.policy.act(straight.params["policy"], obs, jax.random.PRNGKey(0), deterministic=True)
    a2, _ = learner.policy.act(restored.params["policy"], obs, jax.random.PRNGKey(0), deterministic=True)
    np.testing.assert_array_equal(a1, a2)


def test_a_second_run_of_a_config_reuses_its_learner_and_compiled_update(tmp_path, capsys):
    """Within a process, a resume (or another run) of the last config takes its environments,
    model and compiled update as they are; another config builds its own and drops the last."""
    train.run(TINY, tmp_path / "run", resume=False, max_updates=1)
    held = train.kept(train.resolve_devices(TINY))
    assert held.compiled is not None
    runner, compiled = held.runner, held.compiled
    resumed = train.run(TINY, tmp_path / "run", resume=True, max_updates=1)
    assert int(resumed.update) == 2 and "compiles anew" not in capsys.readouterr().out
    assert train.kept(train.resolve_devices(TINY)) is held
    assert (held.runner, held.compiled) == (runner, compiled)
    other = train.kept(train.resolve_devices(dataclasses.replace(TINY, seed=TINY.seed + 1)))
    assert other is not held and other.compiled is None and train.kept.cache_info().currsize == 1
    assert train.kept(train.resolve_devices(TINY)) is not held  # dropped: TINY's learner is built anew


def test_stop_at_steps_counts_the_whole_run_across_resumes(tmp_path, capsys):
    """--stop-at-steps N ends the run at the first update that reaches N env steps in all (32 a
    TINY update), with a checkpoint; a resume with the same N does nothing more, a larger one goes on."""
    run_dir = tmp_path / "run"
    first = train.run(TINY, run_dir, resume=False, stop_at_steps=1)
    assert (int(first.update), int(first.env_steps)) == (1, 32)
    assert checkpoint.manager(run_dir).latest_step() == 1
    assert "stopping at 32 env steps (--stop-at-steps 1)" in capsys.readouterr().out
    assert int(train.run(TINY, run_dir, resume=True, stop_at_steps=32).update) == 1
    assert int(train.run(TINY, run_dir, resume=True, stop_at_steps=33).update) == 2
    with pytest.raises(SystemExit, match=r"--stop-at-steps must be positive, got 0"):
        train.main(["--resume", str(run_dir), "--stop-at-steps", "0"])


def test_a_frozen_set_sweep_runs_its_sets_side_by_side_as_runs_of_their_own(tmp_path, capsys):
    """--policy.frozen_sweep: one process trains every set (each lane as the set alone would:
    tests/test_parallel.py), each lane a run folder of its own (config, checkpoints, log) that
    resumes with the rest; the progress line is each set's mean."""
    argv = ["--policy.kind", "snowflake", "--policy.frozen_sweep", "none,messages+encoder", "--seeds", "2"]
    parsed = from_args(parser("t").parse_args(argv))
    assert parsed.policy.frozen_sets == ((), ("encoder", "messages")) and parsed.lanes == 4
    policy = PolicyConfig(kind="snowflake", hidden=8, steps=1, frozen_sweep=("none", "messages+encoder"))
    config = dataclasses.replace(TINY, policy=policy)
    run_dir = tmp_path / "sweep"
    train.run(config, run_dir, resume=False, max_updates=1)
    lanes = ["frozen-none", "frozen-encoder+messages"]
    assert [d.relative_to(run_dir).as_posix() for d in checkpoint.seed_dirs(config, run_dir)] == [
        f"{lane}/seed_0" for lane in lanes
    ]
    for lane, frozen in zip(lanes, ((), ("encoder", "messages")), strict=True):
        saved = checkpoint.read_config(run_dir / lane / "seed_0")
        assert (saved.policy.frozen, saved.policy.frozen_sweep, saved.seeds) == (frozen, (), 1)
        assert checkpoint.manager(run_dir / lane / "seed_0").latest_step() == 1
    out = capsys.readouterr().out
    assert "(mean of 1 seeds, frozen-none)" in out and "(mean of 1 seeds, frozen-encoder+messages)" in out
    import eval as evaluate  # noqa: PLC0415

    with pytest.raises(ValueError, match=r"holds 2 runs side by side; evaluate its frozen-\*/seed_\* folders"):
        evaluate.policy_for(run_dir, ["cheetah_2_back"], 1, None)
    resumed = train.run(checkpoint.read_config(run_dir), run_dir, resume=True)
    assert [int(u) for u in resumed.update] == [2, 2]
    assert (run_dir / lanes[1] / "seed_0" / "progress.csv").read_text().count("\n") == 3  # header + 2 updates
    with pytest.raises(ValueError, match="only the snowflake policy freezes groups"):
        PolicyConfig(kind="mlp", frozen_sweep=("none",))
    with pytest.raises(ValueError, match=r"entry 'encoder\+decodr' has unknown groups \['decodr'\]"):
        PolicyConfig(frozen_sweep=("encoder+decodr",))


def test_a_topology_sweep_runs_its_graphs_side_by_side_as_runs_of_their_own(tmp_path, capsys):
    """--policy.topology_sweep over two morphologies (K = 2, so lane 1 reads the spec's rows 2-3):
    each lane is a run folder of its own whose parameters are those of a run on that graph alone,
    and eval.py takes the lane folders, not the sweep's."""
    argv = ["--policy.kind", "nervenet", "--policy.topology_sweep", "morphology,star", "--seeds", "2"]
    parsed = from_args(parser("t").parse_args(argv))
    assert parsed.policy.topology_sweep == ("morphology", "star") and parsed.lanes == 4
    assert parsed.lane(3).policy.topology == "star" and parsed.lane(3).seed == 1
    policy = PolicyConfig(kind="nervenet", hidden=8, steps=1, topology_sweep=("morphology", "star"))
    two = ("cheetah_2_back", "cheetah_3_front")  # the second a chain, so its star differs from it
    config = dataclasses.replace(TINY, morphologies=two, policy=policy)
    run_dir = tmp_path / "sweep"
    state = train.run(config, run_dir, resume=False, max_updates=1)
    lanes = ["topology-morphology", "topology-star"]
    assert [d.relative_to(run_dir) for d in checkpoint.seed_dirs(config, run_dir)] == [
        pathlib.Path(lane, "seed_0") for lane in lanes
    ]
    saved = checkpoint.read_config(run_dir / lanes[1] / "seed_0")
    assert (saved.policy.topology, saved.policy.topology_sweep, saved.seeds) == ("star", (), 1)
    assert "(mean of 1 seeds, topology-star)" in capsys.readouterr().out
    alone = train.run(dataclasses.replace(config, policy=saved.policy), tmp_path / "star", resume=False, max_updates=1)
    lanes_params = [jax.tree.leaves(jax.tree.map(lambda x, v=v: x[v], state.params)) for v in range(2)]
    for a, b in zip(lanes_params[1], jax.tree.leaves(alone.params), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-5)
    assert max(float(np.abs(a - b).max()) for a, b in zip(*lanes_params, strict=True)) > 1e-4
    import eval as evaluate  # noqa: PLC0415

    with pytest.raises(ValueError, match=r"holds 2 runs side by side; evaluate its topology-\*/seed_\* folders"):
        evaluate.policy_for(run_dir, ["cheetah_2_back"], 1, None)
    evaluate.policy_for(run_dir / lanes[1] / "seed_0", ["cheetah_3_front"], 1, None)  # a lane is a run
    for bad, match in [
        (dict(kind="nervenet", topology_sweep=("star", "ring")), r"unknown topologies \['ring'\]"),
        (dict(kind="nervenet", topology_sweep=("star", "star")), "names a topology twice"),
        (dict(kind="mlp", topology_sweep=("star",)), "the mlp policy reads no graph"),
        (dict(kind="smp", topology_sweep=("star", "full")), "SMP passes messages along a tree"),
        (dict(topology_sweep=("star",), frozen_sweep=("none",)), "sweeps one of them, not both"),
    ]:
        with pytest.raises(ValueError, match=match):
            PolicyConfig(**bad)


def test_log_every_writes_one_row_over_several_updates(tmp_path):
    """--log-every 2: one CSV row for updates 1-2 whose episodes are both updates' and whose means
    are over those episodes (returns) and updates (losses), as the per-update rows give them by hand."""
    config = dataclasses.replace(TINY, checkpoint_every=2, episode_length=5)  # episodes end in both updates
    train.run(config, tmp_path / "each", resume=False)
    train.run(config, tmp_path / "pairs", resume=False, log_every=2)
    read = lambda name: list(csv.DictReader((tmp_path / name / "progress.csv").open()))  # noqa: E731
    each, (pair,) = read("each"), read("pairs")
    assert [int(r["update"]) for r in each] == [1, 2] and int(pair["update"]) == 2
    counts = [float(r["episodes"]) for r in each]
    assert float(pair["episodes"]) == sum(counts) > 0
    seen = [(float(r["mean_return"]), c) for r, c in zip(each, counts, strict=True) if c > 0]
    np.testing.assert_allclose(float(pair["mean_return"]), sum(x * c for x, c in seen) / sum(c for _, c in seen))
    for key in ("policy_loss", "policy_kl", "step_reward"):
        np.testing.assert_allclose(float(pair[key]), np.mean([float(r[key]) for r in each]), rtol=1e-6)
    with pytest.raises(ValueError, match="--log-every must be >= 1"):
        train.run(config, tmp_path / "bad", resume=False, log_every=0)


def test_merged_metrics_by_hand():
    """Two updates' metrics over two morphologies: episodes summed, returns weighted by them (a
    morphology with none in one update takes the other's), losses averaged, nan losses skipped."""
    first = {"episodes": np.array([1.0, 0.0]), "episode_return": np.array([10.0, 0.0]), "critic_loss": np.nan}
    second = {"episodes": np.array([3.0, 2.0]), "episode_return": np.array([2.0, 5.0]), "critic_loss": 4.0}
    for m, length in ((first, [1.0, 0.0]), (second, [3.0, 6.0])):
        m.update(episode_length=np.array(length), step_reward=np.array([1.0, -1.0]) * m["episodes"].sum())
    out = logging_lib.merged([first, second])
    np.testing.assert_array_equal(out["episodes"], [4.0, 2.0])
    np.testing.assert_allclose(out["episode_return"], [(10 + 3 * 2) / 4, 5.0])
    np.testing.assert_allclose(out["episode_length"], [(1 + 9) / 4, 6.0])
    np.testing.assert_allclose(out["step_reward"], [3.0, -3.0])
    assert out["critic_loss"] == 4.0
    assert logging_lib.merged([first]) is first


def test_fresh_restored_and_updated_states_share_one_compiled_update(tmp_path):
    """A resumed run compiles its update once, as a fresh run does: a restored checkpoint holds
    leaves committed to the device and leaves that are not, and jit compiled every such mix anew
    (a second compilation of the centipede_20 update after each resume: 64 s on an H200)."""
    train.run(TINY, tmp_path / "run", resume=False, max_updates=1)
    config = train.resolve_devices(TINY)
    runner = train.lifted(config)
    dirs = checkpoint.seed_dirs(config, tmp_path / "run")
    restored = train._restore(runner, [checkpoint.manager(d) for d in dirs], dirs, runner.abstract())
    update = runner.update()
    ahead = update.lower(runner.placed(runner.abstract())).as_text()  # what train.py compiles ahead
    assert update.lower(restored).as_text() == ahead
    state, _ = update(restored)
    update(state)
    update(runner.init())
    assert update._cache_size() == 1


def test_checkpoint_of_another_model_is_refused(tmp_path, monkeypatch):
    train.run(TINY, tmp_path / "run", resume=False, max_updates=1)
    abandoned = []  # orbax reads begun and dropped (a refusal after reading arrays) end up here
    monkeypatch.setattr(sys, "unraisablehook", abandoned.append)
    other = dataclasses.replace(TINY, policy=PolicyConfig(kind="nervenet", hidden=8, steps=1))
    learner = train.build(other)
    with pytest.raises(ValueError, match="does not match this model"):
        checkpoint.restore(checkpoint.manager(tmp_path / "run"), learner.init(jax.random.PRNGKey(0)))
    pooled = train.build(dataclasses.replace(TINY, ppo=dataclasses.replace(TINY.ppo, obs_norm="feature")))
    with pytest.raises(ValueError, match="does not match this model.*normalizer"):
        checkpoint.restore(checkpoint.manager(tmp_path / "run"), pooled.init(jax.random.PRNGKey(0)))
    gc.collect()
    assert not abandoned, "a mismatched shape is refused from the checkpoint's metadata, before any array is read"
    with pytest.raises(FileNotFoundError, match="no config.json"):
        checkpoint.read_config(tmp_path / "nothing")


def test_run_folder_without_checkpoints_resumes_from_its_portable_export(tmp_path, capsys):
    """A run folder moved without its (large) checkpoints: the learner resumes exactly, the
    environments from fresh start states; a mismatched or corrupt export is refused by name."""
    run_dir = tmp_path / "moved"
    first = train.run(TINY, run_dir, resume=False, max_updates=1)
    shutil.rmtree(run_dir / "checkpoints")
    restored = train.run(TINY, run_dir, resume=True, max_updates=0)
    out = capsys.readouterr().out
    assert "resumed from the portable export of update 1" in out
    assert "compiles anew" not in out  # a fresh and an exported state run the program compiled ahead
    for name in ("params", "opt_state", "normalizer", "key", "update", "env_steps"):
        jax.tree.map(np.testing.assert_array_equal, getattr(first, name), getattr(restored, name))
    finished = train.run(TINY, run_dir, resume=True)
    assert int(finished.update) == 2
    assert (run_dir / "progress.csv").read_text().count("\n") == 3  # header + 2 updates
    other = dataclasses.replace(TINY, policy=PolicyConfig(kind="nervenet", hidden=8, steps=1))
    with pytest.raises(ValueError, match="does not match this model"):
        checkpoint.restore_portable(run_dir, train.build(other).init(jax.random.PRNGKey(0)))
    export = checkpoint.portable_dir(run_dir) / "2.msgpack"
    with pytest.raises(ValueError, match="only a TD3 export"):  # PPO's schedule lives in its optimiser
        checkpoint.lean_export(export.read_bytes())
    saved = serialization.msgpack_restore(export.read_bytes())
    export.write_bytes(serialization.msgpack_serialize({k: v for k, v in saved.items() if k != "opt_state"}))
    with pytest.raises(ValueError, match="2.msgpack is a lean export"):
        checkpoint.restore_portable(run_dir, train.build(TINY).init(jax.random.PRNGKey(0)))
    (checkpoint.portable_dir(run_dir) / "9.msgpack").write_bytes(b"not msgpack")
    with pytest.raises(ValueError, match="9.msgpack does not match this model or is corrupt"):
        checkpoint.restore_portable(run_dir, train.build(TINY).init(jax.random.PRNGKey(0)))


def test_sigterm_stops_with_a_checkpoint_and_the_run_resumes(tmp_path):
    run_dir = tmp_path / "stopped"
    flags = ["--morphologies", "cheetah_2_back", "--policy.kind", "mlp", "--ppo.num_envs", "2", "--ppo.rollout", "16"]
    flags += ["--ppo.epochs", "2", "--ppo.minibatches", "2", "--total_steps", "32000", "--checkpoint_every", "100000"]
    env = {**os.environ, "JAX_COMPILATION_CACHE_DIR": str(_CACHE), "PYTHONUNBUFFERED": "1"}
    cmd = [sys.executable, "train.py", *flags, "--run-dir", str(run_dir)]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for text in proc.stdout:
        if text.startswith("update"):
            proc.send_signal(signal.SIGTERM)
            break
    out = proc.communicate(timeout=600)[0]
    assert proc.returncode == 0, out
    assert "stopping on SIGTERM: checkpoint at update" in out
    stopped_at = checkpoint.manager(run_dir).latest_step()
    assert 1 <= stopped_at < 1000  # 1,000 updates planned; it stopped early, and saved where
    assert (run_dir / "progress.csv").read_text().count("\n") == stopped_at + 1
    resumed = train.run(checkpoint.read_config(run_dir), run_dir, resume=True, max_updates=1)
    assert int(resumed.update) == stopped_at + 1


def test_runs_keep_a_compilation_cache_already_chosen():
    """train.run (and eval.py) use ~/.cache/amorph-jax only where no cache is chosen: this suite's
    temp dir (conftest) stays the one its programs go to."""
    amorph.xla_flags.use_compilation_cache()
    assert jax.config.jax_compilation_cache_dir == str(_CACHE)


def test_policy_kl_starts_from_the_gaussians_that_acted():
    """Table 5.1's KL of an update is measured from the policy that collected the batch: for the
    same parameters it is 0, so the stored means and log-stds match the batch's inputs."""
    learner = train.build(TINY)
    state = learner.init(jax.random.key(0))
    _, _, ro = jax.jit(learner._rollout)(state, jax.random.key(1))
    flat = flattened(ro)
    assert flat["mean"].shape == flat["action"].shape and len(flat["mean"]) == TINY.ppo.num_envs * TINY.ppo.rollout
    assert abs(float(jax.jit(learner._policy_kl)(state.params, flat))) < 1e-6
    moved = jax.tree.map(lambda x: x + 0.01, state.params)
    assert float(jax.jit(learner._policy_kl)(moved, flat)) > 1e-4


def test_graph_value_critic_trains(tmp_path):
    config = dataclasses.replace(
        TINY, policy=PolicyConfig(kind="nervenet", hidden=8, steps=1), ppo=dataclasses.replace(TINY.ppo, value="graph")
    )
    state = train.run(config, tmp_path / "graph", resume=False, max_updates=1)
    assert int(state.update) == 1
    assert all(np.isfinite(x).all() for x in jax.tree.leaves(state.params))
    assert "body" in state.params["value"]["params"]  # the value head is a graph network
    rows = np.genfromtxt(tmp_path / "graph" / "progress.csv", delimiter=",", names=True, deletechars="")
    assert 0.0 < float(rows["policy_kl"]) < 1.0  # the update moved the policy


def test_default_ppo_run_improves_reward(tmp_path):
    """The first 14 of the README's default run's 32 updates (28,672 steps): the mean reward per
    control step of updates 12-14 beats updates 1-3 by at least 0.1 (measured: -0.14 -> +0.04; the
    whole run reaches about +0.5 per step, mostly forward velocity)."""
    config = dataclasses.replace(Config(), checkpoint_every=100)
    train.run(config, tmp_path / "learn", resume=False, max_updates=14)
    rows = np.genfromtxt(tmp_path / "learn" / "progress.csv", delimiter=",", names=True, deletechars="")
    assert len(rows) == 14
    first, last = rows["step_reward"][:3].mean(), rows["step_reward"][-3:].mean()
    assert last > first + 0.1, (first, last)


def test_the_progress_line_marks_an_update_in_which_no_episode_ended():
    row = {"update": 3, "env_steps": 6144, "steps_per_s": 250.0, "step_reward": 0.3, "approx_kl": 0.00121}
    waiting = progress_line({**row, "mean_return": float("nan"), "mean_length": float("nan")}, ("approx_kl",))
    assert "return         -  length      -  reward/step   0.300  approx_kl 0.00121" in waiting
    ended = progress_line({**row, "mean_return": 346.24, "mean_length": 1000.0}, ())
    assert "return     346.2  length 1000.0  reward/step" in ended and "nan" not in waiting + ended
