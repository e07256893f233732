"""Data parallelism over two (forced) CPU devices and seeds vmapped in one jit.

The device test runs in a child process: the device count of a JAX process is fixed when JAX
starts, and the rest of the suite runs on one device.
"""

import dataclasses
import faulthandler
import functools
import os
import pathlib
import subprocess
import sys
import tempfile

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import envs
from amorph import xla_flags
from amorph.algos.ppo import PPO, PPOConfig
from amorph.algos.td3 import TD3, TD3Config
from amorph.models import GraphSpec, PolicyConfig, make_policy, sweep_spec
from amorph.normalizer import Normalizer
from amorph.parallel import DEVICE_AXIS, Lifted, _buffers, device_mesh, own_buffers, settled
from envs.probes import ProbeEnv

ROOT = pathlib.Path(__file__).resolve().parents[1]
_CHILD_LIMIT_S = 840  # the child took 90-106 s with a cold cache beside a second copy on 2 cores


def _bandit_ppo(devices: int, num_envs: int = 32):
    env = ProbeEnv("bandit", envs.load("cheetah_2_back"), num_envs=num_envs)
    policy = make_policy(PolicyConfig(kind="nervenet", hidden=16, steps=1), GraphSpec.from_env(env))
    config = PPOConfig(num_envs=num_envs, rollout=8, epochs=4, minibatches=4, lr=3e-3)
    axis = DEVICE_AXIS if devices > 1 else None
    return PPO(env, policy, config, 60 * 256 * devices, axis_name=axis, num_devices=devices)


def test_seeds_are_vmapped_and_independent():
    runner = Lifted(_bandit_ppo(1), seeds=[0, 1, 2], devices=1)
    state, update = runner.init(), runner.update()
    for _ in range(2):
        state, metrics = update(state)
    assert metrics["approx_kl"].shape == (3,)
    leaves = [np.asarray(x) for x in jax.tree.leaves(state.params)]
    assert all(x.shape[0] == 3 for x in leaves)
    assert not np.allclose(leaves[0][0], leaves[0][1])  # different seeds, different parameters
    # Seed 1 of the vmapped run equals a run of seed 1 alone.
    alone = Lifted(_bandit_ppo(1), seeds=[1], devices=1)
    single, step = alone.init(), alone.update()
    for _ in range(2):
        single, _ = step(single)
    for a, b in zip(jax.tree.leaves(runner.seed_slice(state, 1)), jax.tree.leaves(single), strict=True):
        np.testing.assert_allclose(a, b, rtol=2e-4, atol=2e-5)


def _bandit_snowflake(frozen=(), sweep=()):
    env = ProbeEnv("bandit", envs.load("cheetah_2_back"), num_envs=16)
    config = PolicyConfig(kind="snowflake", hidden=16, steps=1)
    policy = make_policy(config, GraphSpec.from_env(env))
    ppo = PPOConfig(num_envs=16, rollout=8, epochs=2, minibatches=2, lr=3e-3)
    return PPO(env, policy, ppo, 60 * 128, frozen=frozen, frozen_sweep=sweep)


def test_a_frozen_set_sweep_trains_each_lane_as_that_set_alone():
    """Lanes of one jit that differ only in their frozen set (figure 5.6's jobs side by side) take
    the steps of runs with that set alone: the frozen groups keep their initial values bit for bit,
    and the rest move as the set's own run moves them."""
    sweep = ((), ("embedding", "encoder", "messages", "updater"))
    runner = Lifted(_bandit_snowflake(sweep=sweep), seeds=[1, 1], devices=1, variants=[0, 1])
    state, update = runner.init(), runner.update()
    first = runner.seed_slice(state, 1).params  # a copy: the update donates the state
    first = jax.tree.map(np.asarray, first)
    for _ in range(2):
        state, _ = update(state)
    for v, frozen in enumerate(sweep):
        alone = Lifted(_bandit_snowflake(frozen=frozen), seeds=[1], devices=1)
        single, step = alone.init(), alone.update()
        for _ in range(2):
            single, _ = step(single)
        lane = runner.seed_slice(state, v)
        for a, b in zip(jax.tree.leaves(lane.params), jax.tree.leaves(single.params), strict=True):
            np.testing.assert_allclose(a, b, rtol=2e-4, atol=2e-5)
    net, before = runner.seed_slice(state, 1).params["policy"]["params"]["body"]["net"], first["policy"]["params"]
    for group in sweep[1]:
        for a, b in zip(jax.tree.leaves(net[group]), jax.tree.leaves(before["body"]["net"][group]), strict=True):
            np.testing.assert_array_equal(a, b)
    moved = runner.seed_slice(state, 0).params["policy"]["params"]["body"]["net"]["encoder"]
    assert any(
        bool((np.asarray(a) != b).any())
        for a, b in zip(jax.tree.leaves(moved), jax.tree.leaves(before["body"]["net"]["encoder"]), strict=True)
    )


def _bandit_graphs(kind: str, topology: str = "morphology", sweep=(), td3: bool = False):
    """A learner on the bandit over cheetah_3_front (a chain: its star differs from it)."""
    env = ProbeEnv("bandit", envs.load("cheetah_3_front"), num_envs=16)
    config = PolicyConfig(kind=kind, hidden=16, steps=2, d_model=16, topology=topology, topology_sweep=sweep)
    policy = make_policy(config, sweep_spec(config, env))
    if td3:
        td3_config = TD3Config(
            num_envs=16, batch_size=16, warmup=16, replay_size=256, steps_per_update=2, updates_per_step=1 / 4
        )
        return TD3(env, policy, td3_config, 10**4, graph_lanes=bool(sweep))
    ppo = PPOConfig(num_envs=16, rollout=8, epochs=2, minibatches=2, lr=3e-3)
    return PPO(env, policy, ppo, 60 * 128, graph_lanes=bool(sweep))


@pytest.mark.parametrize(
    "kind, sweep, td3",
    [
        ("nervenet", ("morphology", "star"), False),
        ("transformer", ("none", "line"), True),
        ("smp", ("star", "line"), True),  # the star's lane passes messages as deep as the line's tree
    ],
)
def test_a_topology_sweep_trains_each_lane_as_that_graph_alone(kind, sweep, td3):
    """Lanes of one jit that differ only in their graph (figure 6.1's jobs side by side) take the
    steps of runs on that topology alone, through PPO's rollout and TD3's replay (3 updates: the
    first collects at random, two learn); the two lanes differ, so the graph is read."""
    runner = Lifted(_bandit_graphs(kind, sweep=sweep, td3=td3), seeds=[1, 1], devices=1, variants=[0, 1])
    state, update = runner.init(), runner.update()
    np.testing.assert_array_equal(state.env_state.obs.morph_id[:, 0], [0, 1])  # lane 1 reads the spec's rows 1
    for _ in range(3):
        state, _ = update(state)
    lanes = [jax.tree.leaves(runner.seed_slice(state, v).params) for v in range(2)]
    for v, topology in enumerate(sweep):
        alone = Lifted(_bandit_graphs(kind, topology, td3=td3), seeds=[1], devices=1)
        single, step = alone.init(), alone.update()
        for _ in range(3):
            single, _ = step(single)
        for a, b in zip(lanes[v], jax.tree.leaves(single.params), strict=True):  # float32 rounding under vmap
            np.testing.assert_allclose(a, b, rtol=2e-3, atol=2e-4)
    assert max(float(np.abs(a - b).max()) for a, b in zip(*lanes, strict=True)) > 1e-3


def _shapes(tree):
    return jax.tree.structure(tree), [(x.shape, x.dtype, x.weak_type) for x in jax.tree.leaves(tree)]


def _vmapped_shapes(runner: Lifted):
    """What `Lifted.abstract` stands for: the shapes of the vmapped init, traced whole."""
    init = functools.partial(runner._init_device, starts=runner.starts())
    if runner.devices == 1:
        return jax.eval_shape(init, 0)
    return jax.eval_shape(jax.vmap(init), jnp.arange(runner.devices))


@pytest.mark.parametrize(
    "make, seeds, variants",
    [
        (lambda: _bandit_ppo(1, num_envs=8), [0], None),
        (lambda: _bandit_ppo(1, num_envs=8), [0, 1, 2], None),
        (lambda: _bandit_snowflake(sweep=((), ("encoder",))), [1, 1], [0, 1]),
        (lambda: _bandit_graphs("smp", sweep=("star", "line"), td3=True), [1, 1], [0, 1]),
    ],
    ids=["ppo-one-seed", "ppo-three-seeds", "frozen-sweep", "td3-topology-sweep"],
)
def test_abstract_state_is_the_vmapped_inits(make, seeds, variants):
    """One lane's init traced, with the lanes' axis added, has the vmapped init's tree, shapes,
    dtypes and weak types (a mismatch would restore a checkpoint wrongly or compile the update
    twice); the state `init` builds has them too."""
    runner = Lifted(make(), seeds=seeds, devices=1, variants=variants)
    assert _shapes(runner.abstract()) == _shapes(_vmapped_shapes(runner)) == _shapes(runner.init())


def test_a_topology_sweeps_spec_stacks_each_topologys_rows():
    """Row v * K + k of a sweep's spec is morphology k under topology v, for K = 2 morphologies; a
    transformer's "none" rows attend everywhere (as no mask does)."""
    env = ProbeEnv("bandit", envs.load("walker_3_main"), num_envs=2)
    env.morphologies = [envs.load("walker_3_main"), envs.load("cheetah_3_front")]
    config = PolicyConfig(kind="smp", topology_sweep=("morphology", "line", "star"))
    spec = sweep_spec(config, env)
    assert spec.adjacency.shape == (6, 3, 3) and spec.names[3] == "cheetah_3_front (line)"
    for v, topology in enumerate(config.topology_sweep):
        alone = GraphSpec.from_env(env, topology)
        np.testing.assert_array_equal(spec.adjacency[2 * v : 2 * v + 2], alone.adjacency)
        np.testing.assert_array_equal(spec.parents[2 * v : 2 * v + 2], alone.parents)
        np.testing.assert_array_equal(spec.node_types[2 * v : 2 * v + 2], alone.node_types)
    none = sweep_spec(PolicyConfig(kind="transformer", topology_sweep=("line", "none")), env)
    np.testing.assert_array_equal(none.adjacency[2:], none.mask[2:, :, None] & none.mask[2:, None, :])
    assert sweep_spec(PolicyConfig(kind="nervenet", topology_sweep=("line", "none")), env).adjacency[2:].sum() == 0
    assert sweep_spec(PolicyConfig(kind="nervenet", topology_sweep=("line", "full")), env).parents is None


def _bandit_td3(warmup: int, refill: int = 0):
    env = ProbeEnv("bandit", envs.load("cheetah_2_back"), num_envs=8)
    policy = make_policy(PolicyConfig(kind="transformer", topology="none", d_model=16), GraphSpec.from_env(env, "none"))
    config = TD3Config(
        num_envs=8,
        batch_size=16,
        warmup=warmup,
        replay_size=256,
        steps_per_update=2,
        updates_per_step=1 / 4,
        refill_updates=refill,
    )
    return TD3(env, policy, config, total_steps=10**4)


def test_td3_seeds_skip_their_gradient_steps_during_warm_up():
    """Over vmapped seeds the warm-up stays a cond on the one update counter (vmapped on the
    seeds' own counters it becomes a select that runs the gradient steps too), and each seed
    equals that seed trained alone, through the warm-up and after it."""
    runner = Lifted(_bandit_td3(warmup=32), seeds=[0, 1], devices=1)  # 2 warm-up updates of 16 steps
    state = runner.init()
    assert "cond[" in str(jax.make_jaxpr(runner._over_seeds(runner.learner.update))(state))
    assert "cond[" not in str(jax.make_jaxpr(jax.vmap(runner.learner.update))(state))
    update = runner.update()
    losses = []
    for _ in range(4):
        state, metrics = update(state)
        losses.append(np.asarray(metrics["critic_loss"]))
    assert np.isnan(losses[0]).all() and np.isfinite(losses[1:]).all()  # no gradient step, no loss logged
    rounds = runner.learner.rounds * runner.learner.config.policy_delay
    np.testing.assert_array_equal(state.grad_steps, [3 * rounds] * 2)  # the second update is the first to learn
    alone = Lifted(_bandit_td3(warmup=32), seeds=[1], devices=1)
    single, step = alone.init(), alone.update()
    for _ in range(4):
        single, _ = step(single)
    for a, b in zip(jax.tree.leaves(runner.seed_slice(state, 1)), jax.tree.leaves(single), strict=True):
        np.testing.assert_allclose(a, b, rtol=2e-4, atol=2e-5)


def test_a_td3_frozen_set_sweep_holds_each_lanes_set_and_trains_the_rest():
    """The sweep in TD3's actor optimiser: a lane keeps its set's groups at their initial values
    through learning updates; the lane that freezes nothing moves them."""
    env = ProbeEnv("bandit", envs.load("cheetah_2_back"), num_envs=8)
    policy = make_policy(PolicyConfig(kind="snowflake", hidden=16, steps=1, squash=True), GraphSpec.from_env(env))
    config = TD3Config(
        num_envs=8, batch_size=16, warmup=16, replay_size=256, steps_per_update=2, updates_per_step=1 / 4
    )
    sweep = ((), ("decoder", "encoder", "messages"))
    runner = Lifted(TD3(env, policy, config, 10**4, frozen_sweep=sweep), seeds=[0, 0], devices=1, variants=[0, 1])
    state = runner.init()
    before = jax.tree.map(np.asarray, state.params["policy"]["params"]["body"]["net"])
    update = runner.update()
    for _ in range(3):  # update 0 collects at random, 1 and 2 learn
        state, _ = update(state)
    net = state.params["policy"]["params"]["body"]["net"]
    for group in ("decoder", "encoder", "messages"):
        for a, b in zip(jax.tree.leaves(net[group]), jax.tree.leaves(before[group]), strict=True):
            np.testing.assert_array_equal(np.asarray(a)[1], b[1])  # lane 1 freezes them
        assert any(
            (np.asarray(a)[0] != b[0]).any()
            for a, b in zip(jax.tree.leaves(net[group]), jax.tree.leaves(before[group]), strict=True)
        )
    updater = zip(jax.tree.leaves(net["updater"]), jax.tree.leaves(before["updater"]), strict=True)
    assert any((np.asarray(a)[1] != b[1]).any() for a, b in updater)  # and trains the updater


def test_td3_seeds_refill_an_emptied_buffer_before_they_learn_again():
    """`refill_updates`: after the buffer is emptied (a resume from a portable export), that many
    updates collect and take no gradient step, the cond a branch over vmapped seeds as in warm-up;
    a run from its start learns as with none."""
    runner = Lifted(_bandit_td3(warmup=16, refill=2), seeds=[0, 1], devices=1)  # warm-up: update 0 collects at random
    learner = runner.learner
    # buffer of 32 rows, 2 per update: (counter, rows filled before it) -> whether it learns
    assert learner.capacity == 32 and learner.config.steps_per_update == 2
    assert [bool(learner.learning(c, min(2 * c, 32))) for c in (0, 1, 5, 40)] == [True] * 4  # never emptied
    assert [bool(learner.learning(9, f)) for f in (0, 2, 4)] == [False, False, True]  # emptied: 2 updates first
    assert [bool(learner.learning(100, f)) for f in (0, 2, 4)] == [False, False, True]  # past a full buffer too
    assert bool(_bandit_td3(warmup=16).learning(9, 0))  # without a refill, at once
    state = runner.init()
    assert "cond[" in str(jax.make_jaxpr(runner._over_seeds(learner.update))(state))
    update, per_update = runner.update(), learner.rounds * learner.config.policy_delay
    grad_steps, losses = [], []
    for empty in (False, False, True, False, False, False):
        if empty:  # what a resume from a portable export leaves: no rows
            state = state.replace(replay=state.replay.replace(size=state.replay.size * 0, pos=state.replay.pos * 0))
        state, metrics = update(state)
        grad_steps.append(np.asarray(state.grad_steps).tolist())
        losses.append(bool(np.isfinite(metrics["critic_loss"]).all()))
    assert grad_steps == [[n * per_update] * 2 for n in (1, 2, 2, 2, 3, 4)]
    assert losses == [True, True, False, False, True, True]  # no gradient step, no loss logged
    assert np.asarray(state.replay.size).tolist() == [8, 8]  # the 4 updates since, 2 rows each


def test_own_buffers_copies_only_a_buffer_held_twice():
    x, y = jnp.arange(3.0), jnp.ones(2)
    out = own_buffers({"a": x, "b": x, "c": y})
    assert out["a"] is x and out["c"] is y  # held once: not copied
    assert _buffers(out["b"]) != _buffers(x)
    np.testing.assert_array_equal(out["b"], x)


def test_forced_devices_wait_longer_at_a_collective():
    plain = "--xla_cpu_use_fusion_emitters=false"
    assert xla_flags.cpu_devices_flags(plain) == plain
    forced = xla_flags.cpu_devices_flags(f"{plain} --xla_force_host_platform_device_count=2")
    assert "--xla_cpu_collective_call_terminate_timeout_seconds=1800" in forced
    assert xla_flags.cpu_devices_flags(forced) == forced  # given once, not again


def _child(out: pathlib.Path) -> None:
    """Runs with two host devices: PPO data-parallel on a probe, then train.py on a cheetah."""
    from conftest import tiny_config  # noqa: PLC0415

    import train  # noqa: PLC0415

    assert jax.local_device_count() == 2
    assert not jax.config.values["jax_cpu_enable_async_dispatch"]  # xla_flags turns it off for forced devices
    # The normaliser over two devices equals the statistics of both devices' nodes together.
    rng = np.random.default_rng(0)
    nodes = rng.normal(1.0, 2.0, size=(2, 5, 3, 4)).astype(np.float32)
    mask = rng.random((2, 5, 3)) > 0.3
    mesh = device_mesh(2)

    def fold(n, m):
        return Normalizer.create(4).update(n[0], m[0], DEVICE_AXIS).mean[None]

    spec = jax.sharding.PartitionSpec(DEVICE_AXIS)
    sharded = jax.jit(jax.shard_map(fold, mesh=mesh, in_specs=(spec, spec), out_specs=spec))
    where = jax.sharding.NamedSharding(mesh, spec)
    mean = sharded(*settled(jax.device_put((jnp.asarray(nodes), jnp.asarray(mask)), where)))
    np.testing.assert_allclose(mean[0], nodes[mask].mean(0), rtol=1e-5)
    np.testing.assert_allclose(mean[1], mean[0])
    # So do per-type statistics, type by type.
    types = rng.integers(0, 3, size=mask.shape).astype(np.int32)

    def fold_typed(n, m, g):
        return Normalizer.create(4, groups=3).update(n[0], m[0], DEVICE_AXIS, g[0]).mean[None]

    typed = jax.jit(jax.shard_map(fold_typed, mesh=mesh, in_specs=(spec,) * 3, out_specs=spec))
    mean = typed(*settled(jax.device_put((jnp.asarray(nodes), jnp.asarray(mask), jnp.asarray(types)), where)))
    for t in range(3):
        np.testing.assert_allclose(mean[0, t], nodes[mask & (types == t)].mean(0), rtol=1e-5)
    # PPO over two devices x two seeds learns the bandit, and the replicas stay identical.
    runner = Lifted(_bandit_ppo(2, num_envs=16), seeds=[0, 1], devices=2)
    state, update = runner.init(), runner.update()
    assert _shapes(runner.abstract()) == _shapes(_vmapped_shapes(runner)) == _shapes(state)
    for _ in range(60):
        state, metrics = settled(update(state))
    for x in jax.tree.leaves(state.params):
        np.testing.assert_array_equal(x[0], x[1])
    assert np.all(metrics["step_reward"] > 0.9), metrics["step_reward"]
    assert int(state.env_steps[0, 0]) == 60 * 2 * 16 * 8
    # train.py over both devices (the default), its checkpoint, and eval.py on it.
    state = train.run(tiny_config(), out / "run", resume=False)
    assert train.checkpoint.read_config(out / "run").devices == 2
    for x in jax.tree.leaves(state.params):
        np.testing.assert_array_equal(x[0], x[1])
    import eval as evaluate  # noqa: PLC0415

    returns = evaluate.evaluate_run(out / "run", ["cheetah_2_back"], 2, False, 10, 0)
    assert np.isfinite(returns["cheetah_2_back"]).all()
    np.save(out / "returns.npy", returns["cheetah_2_back"])
    # Two seeds on two devices resume as saved: restored seed by seed, stacked, placed on both.
    two = dataclasses.replace(tiny_config(), seeds=2)
    saved = train.run(two, out / "two", resume=False)
    resumed = train.run(train.checkpoint.read_config(out / "two"), out / "two", resume=True)
    for a, b in zip(jax.tree.leaves(saved.params), jax.tree.leaves(resumed.params), strict=True):
        assert a.shape[:2] == (2, 2)
        np.testing.assert_array_equal(a, b)
    (out / "ok").write_text("ok")


def test_data_parallel_on_two_devices(tmp_path):
    env = dict(os.environ)
    # This process's flags (conftest's), so that both compile alike, and two host devices, with
    # XLA's wait at a collective raised: the suite runs two tests at once on two cores.
    env["XLA_FLAGS"] = xla_flags.cpu_devices_flags(f"{env['XLA_FLAGS']} --xla_force_host_platform_device_count=2")
    env["JAX_PLATFORMS"] = "cpu"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(ROOT / "tests"), env.get("PYTHONPATH", "")])
    proc = subprocess.run(
        [sys.executable, __file__, str(tmp_path)],
        check=False,
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=_CHILD_LIMIT_S + 60,
    )
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (tmp_path / "ok").exists()
    # The two-device run evaluates on this one-device process too, with the same returns.
    import eval as evaluate  # noqa: PLC0415

    returns = evaluate.evaluate_run(tmp_path / "run", ["cheetah_2_back"], 2, False, 10, 0)
    np.testing.assert_allclose(returns["cheetah_2_back"], np.load(tmp_path / "returns.npy"), rtol=1e-5)


if __name__ == "__main__":
    faulthandler.dump_traceback_later(_CHILD_LIMIT_S, exit=True)  # a hang fails with its Python stack
    jax.config.update("jax_compilation_cache_dir", str(pathlib.Path(tempfile.gettempdir()) / "amorph-test-jax-cache"))
    _child(pathlib.Path(sys.argv[1]))
