"""Policies over padded graphs: padding invariance, equivariance, freezing, message passing, fitting.

These tests build the graph from host-side morphology facts and random node features, so they
need no physics and compile quickly.
"""

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
import optax
import pytest

import envs
from amorph.models import GraphSpec, PolicyConfig, frozen_optimizer, make_graph_value, make_policy, make_q
from amorph.models.nervenet import aggregate_mean
from envs.batch import GraphObs

F = 6
MIXED = ("walker_7_main", "cheetah_4_front", "hopper_3")
CONFIGS = {
    "mlp": PolicyConfig(kind="mlp"),
    "nervenet": PolicyConfig(kind="nervenet", steps=2, hidden=16),
    "snowflake": PolicyConfig(kind="snowflake", steps=2, hidden=16),
    "transformer": PolicyConfig(kind="transformer", topology="none", d_model=16),
    "smp": PolicyConfig(kind="smp", hidden=16),
}


def _batch(names, max_nodes, topology, seed=0, pad_value=0.0):
    morphs = [envs.load(n) for n in names]
    spec = GraphSpec.from_morphologies(morphs, topology, max_nodes, F)
    rng = np.random.default_rng(seed)
    nodes = rng.normal(size=(len(names), max_nodes, F)).astype(np.float32)
    nodes = np.where(spec.mask[..., None], nodes, pad_value)
    obs = GraphObs(jnp.asarray(nodes), jnp.asarray(spec.mask), jnp.arange(len(names), dtype=jnp.int32))
    return spec, obs


@pytest.mark.parametrize("kind", list(CONFIGS))
def test_padding_invariance(kind):
    """Same outputs on real nodes for N and N+3 padding, whatever sits in the padded slots."""
    config = CONFIGS[kind]
    spec_a, obs_a = _batch(MIXED, 7, config.topology if kind != "transformer" else "none")
    spec_b, obs_b = _batch(MIXED, 10, config.topology if kind != "transformer" else "none", pad_value=7.0)
    obs_b = obs_b.replace(nodes=obs_b.nodes.at[:, :7].set(obs_a.nodes))
    pol_a, pol_b = make_policy(config, spec_a), make_policy(config, spec_b)
    params = pol_a.init(jax.random.PRNGKey(0), obs_a)
    if kind == "mlp":  # the flat MLP's input size depends on N: padding invariance is not its promise
        params_b = pol_b.init(jax.random.PRNGKey(0), obs_b)
        out = pol_b.apply(params_b, obs_b)[0]
        assert np.all(np.asarray(out)[~np.asarray(obs_b.mask)] == 0)
        return
    mean_a, log_std_a, _ = pol_a.apply(params, obs_a)
    mean_b, log_std_b, _ = pol_b.apply(params, obs_b)
    np.testing.assert_allclose(mean_b[:, :7], mean_a, atol=1e-5)
    np.testing.assert_array_equal(mean_b[:, 7:], 0.0)
    np.testing.assert_allclose(log_std_b[:, :7], log_std_a)


def _permuted(spec, obs, row, perm):
    """Relabel the nodes of batch row `row` by `perm` (new index i holds old node perm[i])."""
    adj = spec.adjacency.copy()
    adj[row] = adj[row][np.ix_(perm, perm)]
    types = spec.node_types.copy()
    types[row] = types[row][perm]
    new_spec = dataclasses.replace(spec, adjacency=adj, node_types=types)
    nodes = np.asarray(obs.nodes).copy()
    nodes[row] = nodes[row][perm]
    return new_spec, obs.replace(nodes=jnp.asarray(nodes))


@pytest.mark.parametrize("kind", ["nervenet", "transformer"])
def test_permutation_equivariance(kind):
    config = CONFIGS[kind]
    spec, obs = _batch(["walker_7_main", "walker_7_main"], 7, "morphology" if kind == "nervenet" else "none")
    perm = np.array([3, 0, 6, 1, 5, 2, 4])
    spec_p, obs_p = _permuted(spec, obs, 1, perm)
    policy, policy_p = make_policy(config, spec), make_policy(config, spec_p)
    params = policy.init(jax.random.PRNGKey(1), obs)
    mean, _, _ = policy.apply(params, obs)
    mean_p, _, _ = policy_p.apply(params, obs_p)
    np.testing.assert_allclose(mean_p[1], mean[1][perm], atol=1e-5)
    np.testing.assert_allclose(mean_p[0], mean[0], atol=1e-6)


def test_mean_aggregation_on_a_hand_built_graph():
    # Edges 0->1, 2->1, 1->0; node 2 receives nothing; a padded node 3 sends to 1 but is masked.
    adj = np.zeros((1, 4, 4), bool)
    adj[0, 1, 0] = adj[0, 1, 2] = adj[0, 0, 1] = adj[0, 1, 3] = True
    messages = jnp.array([[[1.0, 2.0], [3.0, 4.0], [5.0, 10.0], [100.0, 100.0]]])
    mask = jnp.array([[True, True, True, False]])
    out = aggregate_mean(messages, jnp.asarray(adj), mask)
    # node 0: message of node 1 = (3, 4); node 1: mean of (1, 2) and (5, 10) = (3, 6); node 2: none.
    np.testing.assert_allclose(out[0], [[3.0, 4.0], [3.0, 6.0], [0.0, 0.0], [0.0, 0.0]])


def _regression_loss(policy, obs, target):
    def loss(params):
        mean, _, _ = policy.apply(params, obs)
        err = jnp.square(mean - target) * obs.mask
        return err.sum() / obs.mask.sum()

    return loss


def _fit(policy, obs, target, optimizer, steps, params):
    loss_fn = _regression_loss(policy, obs, target)
    opt_state = optimizer.init(params)

    @jax.jit
    def update(params, opt_state):
        loss, grads = jax.value_and_grad(loss_fn)(params)
        updates, opt_state = optimizer.update(grads, opt_state, params)
        return optax.apply_updates(params, updates), opt_state, loss, grads

    first = float(loss_fn(params))
    for _ in range(steps):
        params, opt_state, loss, grads = update(params, opt_state)
    return params, first, float(loss_fn(params)), grads


def _target(obs):
    return jnp.tanh(obs.nodes[..., 0] - 0.5 * obs.nodes[..., 1]) * 0.8 * obs.mask


def test_snowflake_frozen_parameters_stay_bit_identical():
    config = CONFIGS["snowflake"]
    spec, obs = _batch(MIXED, 7, "morphology")
    policy = make_policy(config, spec)
    params = policy.init(jax.random.PRNGKey(2), obs)
    optimizer = frozen_optimizer(optax.adam(3e-3), params, config.frozen)
    new, first, last, grads = _fit(policy, obs, _target(obs), optimizer, 100, params)
    net, new_net, g = params["params"]["body"]["net"], new["params"]["body"]["net"], grads["params"]["body"]["net"]
    for group in config.frozen:
        leaves = (jax.tree.leaves(net[group]), jax.tree.leaves(new_net[group]), jax.tree.leaves(g[group]))
        for a, b, grad in zip(*leaves, strict=True):
            np.testing.assert_array_equal(a, b)
            assert np.abs(grad).sum() > 0  # gradients flow through frozen layers
    changed = jax.tree.leaves(jax.tree.map(lambda a, b: bool((a != b).any()), net["updater"], new_net["updater"]))
    assert all(changed)
    assert last < 0.7 * first


@pytest.mark.parametrize("kind", list(CONFIGS))
def test_each_policy_fits_a_per_node_target_on_a_mixed_batch(kind):
    """Thesis appendix C.3's sanity check: mean squared error on real nodes falls below 40% of its
    starting value within 300 Adam steps (MLP: 25%, it sees every node at once)."""
    config = CONFIGS[kind]
    spec, obs = _batch(MIXED, 7, config.topology if kind != "transformer" else "none")
    policy = make_policy(config, spec)
    params = policy.init(jax.random.PRNGKey(3), obs)
    frozen = config.frozen if kind == "snowflake" else ()
    optimizer = frozen_optimizer(optax.adam(3e-3), params, frozen)
    _, first, last, _ = _fit(policy, obs, _target(obs), optimizer, 300, params)
    assert last < (0.25 if kind == "mlp" else 0.4) * first, (first, last)


@pytest.mark.parametrize("kind", ["transformer", "smp"])
def test_twin_q_ensemble_per_node(kind):
    config = CONFIGS[kind]
    spec, obs = _batch(MIXED, 7, "none" if kind == "transformer" else "morphology")
    q, graph_fn = make_q(config, spec)
    action = jnp.ones(obs.mask.shape) * obs.mask
    params = q.init(jax.random.PRNGKey(4), obs.nodes, obs.mask, graph_fn(obs.morph_id), action)
    value, per_node = q.apply(params, obs.nodes, obs.mask, graph_fn(obs.morph_id), action)
    assert value.shape == (2, 3) and per_node.shape == (2, 3, 7)
    assert not np.allclose(value[0], value[1])  # two independently initialised critics
    mask = np.asarray(obs.mask)
    expected = (np.asarray(per_node) * mask).sum(-1)
    if kind == "transformer":
        expected = expected / mask.sum(-1)
    np.testing.assert_allclose(value, expected, rtol=1e-5)


def test_smp_errors_on_non_tree_and_too_many_children():
    spec, _ = _batch(["walker_7_main"], 7, "full")
    with pytest.raises(ValueError, match="not one"):
        make_policy(PolicyConfig(kind="smp"), spec)
    spec, _ = _batch(["walker_7_main"], 7, "star")
    with pytest.raises(ValueError, match="walker_7_main: node 0 has 6 children under topology 'star'; this SMP model"):
        make_policy(PolicyConfig(kind="smp", max_children=3), spec)
    make_policy(PolicyConfig(kind="smp", max_children=6), spec)  # a star of 7 nodes needs 6


def test_policy_config_names_a_bad_topology():
    with pytest.raises(ValueError, match="policy.topology must be one of .*got 'ring'"):
        PolicyConfig(kind="nervenet", topology="ring")
    with pytest.raises(ValueError, match="policy.topology 'full': SMP passes messages along a tree"):
        PolicyConfig(kind="smp", topology="full")
    PolicyConfig(kind="nervenet", topology="full")  # a GNN takes any graph


def test_transformer_attention_respects_padding_and_topology():
    spec, obs = _batch(["walker_2_main", "walker_7_main"], 7, "morphology")
    policy = make_policy(PolicyConfig(kind="transformer", topology="morphology", d_model=16), spec)
    params = policy.init(jax.random.PRNGKey(5), obs)
    _, _, extras = policy.apply(params, obs)
    attention = np.asarray(extras["attention"])  # [layers, B, heads, N, N]
    assert attention.shape == (3, 2, 2, 7, 7)
    np.testing.assert_allclose(attention[:, 0, :, :2, 2:], 0.0, atol=1e-6)  # walker_2 never sees padding
    allowed = spec.adjacency[1] | np.eye(7, dtype=bool)
    assert np.all(attention[:, 1][:, :, ~allowed] < 1e-6)


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match="policy.kind"):
        PolicyConfig(kind="gnn")
    with pytest.raises(ValueError, match="policy.frozen"):
        PolicyConfig(frozen=("encoder", "weights"))


def test_every_policy_acts_jitted_on_a_mixed_env_batch():
    from conftest import cached_env, jitted

    env = cached_env(["walker_7_main", "cheetah_2_back", "hopper_3"], num_envs=2)
    reset, _ = jitted(env)
    obs = reset(jax.random.PRNGKey(0)).obs
    for kind, config in CONFIGS.items():
        topology = "none" if kind == "transformer" else "morphology"
        policy = make_policy(config, GraphSpec.from_env(env, topology))
        params = policy.init(jax.random.PRNGKey(1), obs)
        action, extras = jax.jit(policy.act)(params, obs, jax.random.PRNGKey(2))
        assert action.shape == (6, 7) and np.isfinite(action).all(), kind
        np.testing.assert_array_equal(np.asarray(action)[~np.asarray(obs.mask)], 0.0)
        assert extras["mean"].shape == extras["log_std"].shape == (6, 7)


@pytest.mark.parametrize("kind", ["nervenet", "transformer"])
def test_graph_value_head_is_padding_invariant(kind):
    config = CONFIGS[kind]
    topology = config.topology
    spec_a, obs_a = _batch(MIXED, 7, topology)
    spec_b, obs_b = _batch(MIXED, 9, topology, pad_value=-3.0)
    obs_b = obs_b.replace(nodes=obs_b.nodes.at[:, :7].set(obs_a.nodes))
    value_a, value_b = make_graph_value(config, spec_a), make_graph_value(config, spec_b)
    graph_a = make_policy(config, spec_a).graph(obs_a.morph_id)
    graph_b = make_policy(config, spec_b).graph(obs_b.morph_id)
    params = value_a.init(jax.random.PRNGKey(6), obs_a.nodes, obs_a.mask, graph_a)
    v_a = value_a.apply(params, obs_a.nodes, obs_a.mask, graph_a)
    v_b = value_b.apply(params, obs_b.nodes, obs_b.mask, graph_b)
    assert v_a.shape == (3,)
    np.testing.assert_allclose(v_a, v_b, atol=1e-5)


def test_nervenet_one_propagation_step_against_numpy():
    """A 3-node chain 0 - 1 - 2 plus one padded node, recomputed in numpy from the parameters."""
    from amorph.models.nervenet import NerveNet

    net = NerveNet(steps=1, hidden=4)
    rng = np.random.default_rng(7)
    x = rng.normal(size=(1, 4, 2)).astype(np.float32)
    mask = np.array([[True, True, True, False]])
    adj = np.zeros((1, 4, 4), bool)
    for s, r in [(0, 1), (1, 0), (1, 2), (2, 1), (3, 1)]:  # the padded node 3 "sends" to 1: ignored
        adj[0, r, s] = True
    types = np.array([[0, 1, 2, 0]], np.int32)
    params = net.init(jax.random.PRNGKey(0), jnp.asarray(x), jnp.asarray(mask), jnp.asarray(adj), jnp.asarray(types))
    got = np.asarray(net.apply(params, jnp.asarray(x), jnp.asarray(mask), jnp.asarray(adj), jnp.asarray(types)))
    p = jax.tree.map(np.asarray, params["params"])

    def dense(layer, v):
        return v @ layer["kernel"] + layer["bias"]

    def sigmoid(v):
        return 1 / (1 + np.exp(-v))

    out = np.zeros((4, 1))
    h = np.concatenate([np.tanh(dense(p["encoder"]["Dense_0"], x[0])), p["embedding"]["embedding"][types[0]]], -1)
    h = h * mask[0, :, None]
    msg = h
    for name in ("Dense_0", "Dense_1", "Dense_2"):
        msg = np.tanh(dense(p["messages"][name], msg))
    senders = {0: [1], 1: [0, 2], 2: [1]}  # real incoming edges only
    u = p["updater"]
    for r in range(3):
        agg = np.mean([msg[s] for s in senders[r]], axis=0)
        t = types[0, r]
        gi = agg @ u["input_kernel"][t] + u["bias"][t]
        gh = h[r] @ u["hidden_kernel"][t]
        reset, update = sigmoid(gi[:4] + gh[:4]), sigmoid(gi[4:8] + gh[4:8])
        new = np.tanh(gi[8:] + reset * gh[8:])
        h_r = (1 - update) * new + update * h[r]
        hidden = np.tanh(dense(p["decoder"]["Dense_0"], h_r))
        out[r] = dense(p["decoder"]["Dense_1"], hidden)
    np.testing.assert_allclose(got[0], out, atol=1e-5)
    # The typed GRU told the batch's type rows gives the same output, per row and per type.
    for rows in [(tuple(types[0]),), (tuple(types[0]), (1, 1, 2, 2)), (tuple(types[0]), (0, 1, 2, 1), (2, 2, 1, 0))]:
        known = NerveNet(steps=1, hidden=4, type_rows=rows)
        sub = known.apply(params, jnp.asarray(x), jnp.asarray(mask), jnp.asarray(adj), jnp.asarray(types))
        np.testing.assert_allclose(np.asarray(sub)[0], out, atol=1e-5)
