"""TD3 and the learners on probe environments: targets by hand, known optima, a real run, resume."""

import dataclasses
import shutil
import types

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from conftest import constant_output
from flax import serialization

import envs
import train
from amorph import checkpoint
from amorph.algos.ppo import PPO, PPOConfig
from amorph.algos.td3 import TD3, TD3Config, critic_loss, saturated_fraction, td3_targets
from amorph.config import Config
from amorph.models import GraphSpec, PolicyConfig, make_policy
from envs.probes import ProbeEnv


def test_td3_targets_by_hand():
    # Per node: r + gamma (1 - terminal) min(Q1', Q2').
    # row 0: 1 + 0.9 * min(2, 3) = 2.8 and 1 + 0.9 * min(5, 4) = 4.6; row 1 is terminal: 0.5.
    reward, terminal = jnp.array([1.0, 0.5]), jnp.array([0.0, 1.0])
    q_next = jnp.array([[[2.0, 5.0], [7.0, 7.0]], [[3.0, 4.0], [1.0, 9.0]]])  # [2, B, N]
    np.testing.assert_allclose(td3_targets(reward, terminal, q_next, 0.9), [[2.8, 4.6], [0.5, 0.5]], rtol=1e-6)


def test_critic_loss_by_hand_ignores_padding():
    # Twin 1 errors (1, 2 | 0, pad) -> (1 + 4) / 2 = 2.5 and 0 -> mean 1.25; twin 2 errors 0 -> 0.
    targets = jnp.array([[1.0, 1.0], [3.0, 3.0]])
    q = jnp.array([[[2.0, 3.0], [3.0, 99.0]], [[1.0, 1.0], [3.0, -5.0]]])
    mask = jnp.array([[True, True], [True, False]])
    np.testing.assert_allclose(float(critic_loss(q, targets, mask)), 1.25, rtol=1e-6)


def test_saturated_fraction_by_hand_ignores_padding():
    # Real actions 0.995, -1.0, 0.5, 0.2, -0.99 (0.999 is padding): two beyond 0.99 of five.
    action = jnp.array([[0.995, -1.0, 0.5], [0.2, 0.999, -0.99]])
    mask = jnp.array([[True, True, True], [True, False, True]])
    np.testing.assert_allclose(float(saturated_fraction(action, mask)), 0.4, rtol=1e-6)


def _probe(kind, num_envs=64):
    return ProbeEnv(kind, envs.load("cheetah_2_back"), num_envs=num_envs)


def _train(learner, updates, seed=0):
    state = learner.init(jax.random.PRNGKey(seed))
    update = jax.jit(learner.update)
    for _ in range(updates):
        state, metrics = update(state)
    return state, metrics


def test_td3_finds_the_bandit_optimum():
    """The optimal action t(s) gives reward 1; a uniform random action about 1 - 0.45."""
    env = _probe("bandit")
    policy = make_policy(PolicyConfig(kind="transformer", topology="none", d_model=32), GraphSpec.from_env(env, "none"))
    config = TD3Config(
        num_envs=64, batch_size=128, warmup=64, replay_size=4096, steps_per_update=4, updates_per_step=1 / 16, lr=1e-3
    )
    learner = TD3(env, policy, config, total_steps=10**6)
    state, metrics = _train(learner, 150)
    assert float(metrics["saturated_actions"]) < 0.05  # the optimum lies within ±0.6
    obs = env.reset(jax.random.PRNGKey(5)).obs
    action = learner.actor(state.params["policy"], obs)
    err = np.asarray(jnp.abs(action - env.target(obs.nodes)))[:, np.asarray(env.actuated)]
    assert np.mean(err) < 0.1, np.mean(err)
    q, _ = learner.q(state.params["q"], obs, action)
    np.testing.assert_allclose(np.asarray(q).mean(), 1.0, atol=0.1)  # Q of the optimum is its reward


def test_td3_unrolled_gradient_loop_gives_the_same_parameters():
    env = _probe("bandit", num_envs=8)
    policy = make_policy(PolicyConfig(kind="transformer", topology="none", d_model=16), GraphSpec.from_env(env, "none"))
    config = TD3Config(num_envs=8, batch_size=16, warmup=8, replay_size=256, steps_per_update=4)  # 16 rounds
    params = []
    for unroll in (1, 2):
        state, _ = _train(TD3(env, policy, dataclasses.replace(config, unroll=unroll), total_steps=10**5), 2)
        params.append(state.params)
    jax.tree.map(lambda a, b: np.testing.assert_allclose(a, b, rtol=1e-4, atol=2e-5), *params)  # fusion rounding


def test_td3_logs_a_saturated_actor():
    """An actor whose kernels are zero and output bias 10 puts every action at tanh(10): its
    update's saturated_actions is 1 (the actor step's batch, before that step moves it)."""
    env = _probe("bandit", num_envs=8)
    policy = make_policy(PolicyConfig(kind="transformer", topology="none", d_model=16), GraphSpec.from_env(env, "none"))
    learner = TD3(
        env, policy, TD3Config(num_envs=8, batch_size=16, warmup=8, replay_size=256, steps_per_update=4), 10**5
    )
    state = learner.init(jax.random.PRNGKey(0))
    state = state.replace(params={**state.params, "policy": constant_output(state.params["policy"], 10.0)})
    _, metrics = jax.jit(learner.update)(state)
    assert float(metrics["saturated_actions"]) == 1.0


def test_ppo_finds_the_bandit_optimum():
    env = _probe("bandit")
    policy = make_policy(PolicyConfig(kind="nervenet", hidden=16, steps=1), GraphSpec.from_env(env))
    learner = PPO(env, policy, PPOConfig(num_envs=64, rollout=8, epochs=4, minibatches=4, lr=3e-3), 80 * 512)
    state, metrics = _train(learner, 80)
    assert float(metrics["step_reward"][0]) > 0.9, metrics["step_reward"]


def test_ppo_value_bootstraps_through_truncation():
    """Reward 1 forever, truncated every 3 steps: V = 1 / (1 - 0.5) = 2 everywhere. Treating the
    truncation as termination would give 1.75, 1.5, 1 (mean 1.42)."""
    env = _probe("constant")
    policy = make_policy(PolicyConfig(kind="mlp"), GraphSpec.from_env(env))
    config = PPOConfig(num_envs=64, rollout=8, epochs=4, minibatches=4, gamma=0.5, lr=3e-3)
    learner = PPO(env, policy, config, 60 * 512)
    state, _ = _train(learner, 60)
    obs = env.reset(jax.random.PRNGKey(3)).obs
    value = learner.value_fn(state.params["value"], learner.normalize(state.normalizer, obs))
    np.testing.assert_allclose(np.asarray(value).mean(), 2.0, atol=0.15)


TINY_TD3 = Config(
    morphologies=("cheetah_2_back",),
    algo="td3",
    total_steps=4 * 32,
    checkpoint_every=1,
    policy=PolicyConfig(kind="transformer", topology="none", d_model=16),
    td3=TD3Config(num_envs=2, batch_size=8, warmup=32, replay_size=256, steps_per_update=16, updates_per_step=0.25),
)


def test_td3_stop_and_resume_is_bit_identical(tmp_path, capsys):
    """Replay buffer, targets, optimiser and RNG come back: 4 updates = 2 + stop + resume 2. The
    same folder carried without its checkpoints resumes from its exports with an empty buffer."""
    straight = train.run(TINY_TD3, tmp_path / "straight", resume=False)
    train.run(TINY_TD3, tmp_path / "split", resume=False, max_updates=2)
    shutil.copytree(tmp_path / "split", tmp_path / "carried", ignore=shutil.ignore_patterns("checkpoints"))
    resumed = train.run(checkpoint.read_config(tmp_path / "split"), tmp_path / "split", resume=True)
    assert int(resumed.update) == 4 and int(resumed.grad_steps) == int(straight.grad_steps) > 0
    for a, b in zip(jax.tree.leaves(straight), jax.tree.leaves(resumed), strict=True):
        np.testing.assert_array_equal(a, b)
    assert (
        (tmp_path / "split" / "progress.csv")
        .read_text()
        .splitlines()[0]
        .endswith("critic_loss,actor_loss,q,saturated_actions,episodes,episodes/cheetah_2_back")
    )
    assert "compiles anew" not in capsys.readouterr().out  # fresh and restored states run the program compiled ahead
    shutil.copytree(tmp_path / "carried", tmp_path / "lean")
    carried = train.run(checkpoint.read_config(tmp_path / "carried"), tmp_path / "carried", resume=True)
    out = capsys.readouterr().out
    assert "resumed from the portable export of update 2" in out and "an empty replay buffer" in out
    # counters and learning go on; the buffer holds only the two updates since (16 rows each)
    assert int(carried.update) == 4 and int(carried.grad_steps) == int(straight.grad_steps)
    assert int(carried.replay.size) == 2 * 16 < int(straight.replay.size)
    # A lean export (what experiments/run.py --pack carries for TD3): the parameters as saved,
    # targets set to them, the optimiser fresh; the counters go on.
    export = checkpoint.portable_dir(tmp_path / "lean") / "2.msgpack"
    data = export.read_bytes()
    full = serialization.msgpack_restore(data)
    export.write_bytes(checkpoint.lean_export(data))
    assert checkpoint.portable_is_lean(tmp_path / "lean") and len(export.read_bytes()) < len(data) / 2
    assert checkpoint.lean_export(export.read_bytes()) == export.read_bytes()  # lean stays lean
    warm = train.run(checkpoint.read_config(tmp_path / "lean"), tmp_path / "lean", resume=True, max_updates=0)
    out = capsys.readouterr().out
    assert "resumed from the lean portable export of update 2" in out and "a fresh optimiser" in out
    fresh = train.build(TINY_TD3).init(jax.random.PRNGKey(0))
    assert int(warm.update) == 2 and int(warm.grad_steps) == int(full["grad_steps"])
    for saved, params, target in zip(
        jax.tree.leaves(full["params"]), jax.tree.leaves(warm.params), jax.tree.leaves(warm.target), strict=True
    ):
        np.testing.assert_array_equal(saved, params)
        np.testing.assert_array_equal(params, target)
    jax.tree.map(np.testing.assert_array_equal, warm.opt_state, fresh.opt_state)


def test_td3_config_errors_name_the_field():
    with pytest.raises(ValueError, match="td3.tau"):
        TD3Config(tau=0)
    with pytest.raises(ValueError, match="td3.batch_size"):
        TD3Config(batch_size=0)
    with pytest.raises(ValueError, match="policy.squash"):
        dataclasses.replace(TINY_TD3, policy=PolicyConfig(kind="mlp", squash=False))


def test_replay_bytes_match_the_buffer_and_a_buffer_too_large_is_refused(tmp_path, monkeypatch):
    learner = train.lifted(train.resolve_devices(TINY_TD3)).learner
    replay = jax.eval_shape(learner.init, jax.random.PRNGKey(0)).replay
    assert learner.replay_bytes() == sum(x.size * x.dtype.itemsize for x in jax.tree.leaves(replay))
    assert learner.replay_bytes() > 4 * 2 * 256 * learner.env.max_nodes * learner.env.feature_size  # obs, next_obs
    # 2 seeds need twice one seed's buffer: refused with 1.5 buffers free, before anything is written
    monkeypatch.setattr(train, "free_bytes", lambda device: 3 * learner.replay_bytes() // 2)
    with pytest.raises(ValueError, match=r"td3.replay_size: 2 seed\(s\) x 1 morphologies x 256 transitions"):
        train.run(dataclasses.replace(TINY_TD3, seeds=2), tmp_path / "run", resume=False)
    assert not (tmp_path / "run").exists()
    # two forced CPU devices share the host's memory: one seed's buffer on each needs 2 buffers
    two_cpu_devices = types.SimpleNamespace(learner=learner, devices=2)
    with pytest.raises(ValueError, match="2 cpu devices share"):
        train.check_memory(two_cpu_devices, TINY_TD3)
    train.check_memory(types.SimpleNamespace(learner=learner, devices=1), TINY_TD3)


def test_td3_improves_cheetah_reward_for_two_vmapped_seeds(tmp_path):
    """40 updates of 256 steps on cheetah_2_back, two seeds in one jit: in each seed the mean reward
    per control step of the last 5 updates beats the first 5 (random warm-up) by at least 0.2
    (measured: -0.04 -> 0.47 and -0.08 -> 0.37)."""
    config = Config(
        morphologies=("cheetah_2_back",),
        algo="td3",
        total_steps=40 * 256,
        checkpoint_every=100,
        seeds=2,
        policy=PolicyConfig(kind="mlp"),
        td3=TD3Config(
            num_envs=16, batch_size=100, warmup=256, replay_size=100_000, steps_per_update=16, lr=1e-3, max_grad_norm=1
        ),
    )
    state = train.run(config, tmp_path / "run", resume=False)
    for seed in (0, 1):
        folder = tmp_path / "run" / f"seed_{seed}"
        assert checkpoint.read_config(folder).seed == seed
        rows = np.genfromtxt(folder / "progress.csv", delimiter=",", names=True, deletechars="")
        first, last = rows["step_reward"][:5].mean(), rows["step_reward"][-5:].mean()
        assert last > first + 0.2, (seed, first, last)
    # Resuming the finished run restores both seeds' states, stacked as they were.
    resumed = train.run(checkpoint.read_config(tmp_path / "run"), tmp_path / "run", resume=True)
    for a, b in zip(jax.tree.leaves(state.params), jax.tree.leaves(resumed.params), strict=True):
        np.testing.assert_array_equal(a, b)
