"""Policies and critics over the padded graph batch, behind one interface.

    policy = make_policy(PolicyConfig(kind="snowflake"), GraphSpec.from_env(env))
    params = policy.init(key, state.obs)
    action, extras = policy.act(params, state.obs, key)          # [B, N], masked
    mean, log_std, extras = policy.apply(params, state.obs)

kinds: mlp (flat padded observation), nervenet, snowflake (nervenet with `frozen` groups held at
their initial values by `frozen_optimizer`), transformer (Amorpheus), smp. `topology` chooses the
graph (amorph.graph.TOPOLOGIES); the transformer uses it only as an attention mask and defaults
to "none" (fully connected by nature).
"""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax
from flax import linen as nn
from flax import traverse_util

from amorph.graph import TOPOLOGIES, TREES
from amorph.models.common import MLP, NUM_NODE_TYPES, GraphSpec, masked_mean
from amorph.models.nervenet import NerveNet
from amorph.models.smp import SMP
from amorph.models.transformer import Transformer

KINDS = ("mlp", "nervenet", "snowflake", "transformer", "smp")
GROUPS = ("encoder", "embedding", "messages", "updater", "decoder")

__all__ = [
    "KINDS",
    "GraphSpec",
    "GraphValue",
    "Policy",
    "PolicyConfig",
    "frozen_optimizer",
    "make_graph_value",
    "make_policy",
    "make_q",
    "sweep_spec",
]


@dataclasses.dataclass(frozen=True)
class PolicyConfig:
    kind: str = "snowflake"  # mlp, nervenet, snowflake, transformer (Amorpheus) or smp
    topology: str = "morphology"  # graph for graph models: morphology, star, line, full or none (transformer: mask)
    steps: int = 4  # NerveNet propagation steps
    hidden: int = 64  # NerveNet hidden size / SMP hidden size
    frozen: tuple[str, ...] = ("encoder", "messages", "decoder")  # frozen: encoder/embedding/messages/updater/decoder
    # A sweep replaces `frozen`: seeds x sets lanes in one jit, each set's lanes in
    # RUN_DIR/frozen-<groups>/seed_<n>/ (see frozen_optimizer)
    frozen_sweep: tuple[str, ...] = ()  # frozen sets trained side by side (each: groups joined by "+", or "none")
    # A topology sweep replaces `topology` likewise: lanes in RUN_DIR/topology-<name>/seed_<n>/ (see sweep_spec)
    topology_sweep: tuple[str, ...] = ()  # graphs trained side by side, one lane per seed and topology
    max_children: int = 3  # SMP: children concatenated per node
    d_model: int = 128  # transformer width
    init_log_std: float = 0.0  # state-independent log-std at initialisation
    squash: bool | None = None  # tanh on the mean action; None: as the kind's original (transformer, smp)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"policy.kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        unknown = set(self.frozen) - set(GROUPS)
        if unknown:
            raise ValueError(f"policy.frozen has unknown groups {sorted(unknown)}; known: {', '.join(GROUPS)}")
        for entry in self.frozen_sweep:
            unknown = set(_sweep_groups(entry)) - set(GROUPS)
            if unknown:
                raise ValueError(
                    f"policy.frozen_sweep entry {entry!r} has unknown groups {sorted(unknown)}; known: "
                    f'{", ".join(GROUPS)} (a set\'s groups joined by "+", sets by ",", "none" for a set that '
                    "freezes nothing)"
                )
        if len(set(self.frozen_sets)) != len(self.frozen_sets):
            raise ValueError(f"policy.frozen_sweep names a frozen set twice: {','.join(self.frozen_sweep)}")
        if self.frozen_sweep and self.kind != "snowflake":
            raise ValueError(f"policy.frozen_sweep: only the snowflake policy freezes groups, not {self.kind!r}")
        self._check_topology_sweep()
        if self.steps < 1 or self.hidden < 2 or self.max_children < 1:
            raise ValueError("policy.steps, policy.hidden and policy.max_children must be positive")
        if self.topology not in TOPOLOGIES:
            raise ValueError(f"policy.topology must be one of {', '.join(TOPOLOGIES)}, got {self.topology!r}")
        if self.kind == "smp" and self.topology not in TREES:
            raise ValueError(
                f"policy.topology {self.topology!r}: SMP passes messages along a tree; choose one of {', '.join(TREES)}"
            )

    def _check_topology_sweep(self) -> None:
        sweep = self.topology_sweep
        if not sweep:
            return
        unknown = [t for t in sweep if t not in TOPOLOGIES]
        if unknown:
            raise ValueError(
                f"policy.topology_sweep has unknown topologies {unknown}; choose from {', '.join(TOPOLOGIES)}"
            )
        if len(set(sweep)) != len(sweep):
            raise ValueError(f"policy.topology_sweep names a topology twice: {','.join(sweep)}")
        if self.frozen_sweep:
            raise ValueError("policy.topology_sweep and policy.frozen_sweep: a run sweeps one of them, not both")
        if self.kind == "mlp":
            raise ValueError("policy.topology_sweep: the mlp policy reads no graph")
        if self.kind == "smp" and not set(sweep) <= set(TREES):
            raise ValueError(
                f"policy.topology_sweep {','.join(sweep)}: SMP passes messages along a tree; choose from "
                f"{', '.join(TREES)}"
            )

    @property
    def lanes(self) -> tuple[PolicyConfig, ...]:
        """The policy of each of a sweep's variants, as a run without a sweep (one: this policy)."""
        if self.frozen_sweep:
            return tuple(dataclasses.replace(self, frozen=s, frozen_sweep=()) for s in self.frozen_sets)
        if self.topology_sweep:
            return tuple(dataclasses.replace(self, topology=t, topology_sweep=()) for t in self.topology_sweep)
        return (self,)

    @property
    def lane_names(self) -> tuple[str, ...]:
        """The folder of each variant's lanes: frozen-<groups> or topology-<name> (() without a sweep)."""
        if self.frozen_sweep:
            return tuple(lane_name(s) for s in self.frozen_sets)
        return tuple(f"topology-{t}" for t in self.topology_sweep)

    @property
    def frozen_sets(self) -> tuple[tuple[str, ...], ...]:
        """frozen_sweep as sets of groups, in its order (sorted within a set)."""
        return tuple(tuple(sorted(_sweep_groups(entry))) for entry in self.frozen_sweep)

    @property
    def squashed(self) -> bool:
        return self.kind in ("transformer", "smp") if self.squash is None else self.squash


def _sweep_groups(entry: str) -> tuple[str, ...]:
    return () if entry == "none" else tuple(g for g in entry.split("+") if g)


def lane_name(frozen: tuple[str, ...]) -> str:
    """The folder of a frozen-set sweep's lanes that freeze `frozen`: frozen-<sorted groups joined by +>."""
    return "frozen-" + ("+".join(sorted(frozen)) or "none")


class Graph(NamedTuple):
    """Per-row graph arrays gathered by morph_id (jnp)."""

    adjacency: jax.Array  # [B, N, N]
    types: jax.Array  # [B, N]
    parents: jax.Array | None  # [B, N]
    children: jax.Array | None  # [B, N, C]


def _tree_depth(parents: np.ndarray) -> int:
    depth = 0
    for row in parents:
        d = np.zeros(len(row), int)
        for i, p in enumerate(row):
            d[i] = d[p] + 1 if p >= 0 else 1
        depth = max(depth, int(d.max()))
    return depth


class _Body(nn.Module):
    """The per-node output network of a policy kind: [B, N, F] -> ([B, N], attention or None)."""

    config: PolicyConfig
    max_nodes: int
    sweeps: int
    out: int = 1
    types: tuple[tuple[int, ...], ...] = ()  # the batch's distinct node-type rows (NerveNet's typed GRU)

    @nn.compact
    def __call__(self, nodes, mask, graph: Graph):
        c = self.config
        nodes = nodes * mask[..., None]
        if c.kind == "mlp":
            flat = nodes.reshape(nodes.shape[0], -1)
            y = MLP((64, 64, self.max_nodes * self.out), final_act=False, name="mlp")(flat)
            return y.reshape(nodes.shape[0], self.max_nodes, self.out) * mask[..., None], None
        if c.kind in ("nervenet", "snowflake"):
            net = NerveNet(c.steps, c.hidden, self.out, type_rows=self.types, name="net")
            return net(nodes, mask, graph.adjacency, graph.types), None
        if c.kind == "transformer":
            attend = graph.adjacency if c.topology != "none" or c.topology_sweep else None  # see sweep_spec
            return Transformer(d_model=c.d_model, out=self.out, name="net")(nodes, mask, attend)
        return SMP(hidden=c.hidden, out=self.out, sweeps=self.sweeps, name="net")(
            nodes, mask, graph.children, graph.parents
        ), None


class _PolicyModule(nn.Module):
    config: PolicyConfig
    max_nodes: int
    sweeps: int
    types: tuple[tuple[int, ...], ...] = ()

    @nn.compact
    def __call__(self, nodes, mask, graph: Graph):
        body = _Body(self.config, self.max_nodes, self.sweeps, types=self.types, name="body")
        y, attention = body(nodes, mask, graph)
        mean = y[..., 0]
        if self.config.squashed:
            mean = jnp.tanh(mean)
        log_std_table = self.param("log_std", nn.initializers.constant(self.config.init_log_std), (NUM_NODE_TYPES,))
        log_std = log_std_table[graph.types]
        return mean * mask, log_std, attention


@dataclasses.dataclass(frozen=True, eq=False)
class Policy:
    config: PolicyConfig
    spec: GraphSpec
    module: nn.Module
    children: np.ndarray | None

    def graph(self, morph_id: jax.Array) -> Graph:
        s = self.spec
        parents = None if s.parents is None else jnp.asarray(s.parents)[morph_id]
        children = None if self.children is None else jnp.asarray(self.children)[morph_id]
        return Graph(jnp.asarray(s.adjacency)[morph_id], jnp.asarray(s.node_types)[morph_id], parents, children)

    def init(self, key: jax.Array, obs) -> Any:
        return self.module.init(key, obs.nodes, obs.mask, self.graph(obs.morph_id))

    def apply(self, params, obs):
        """(mean [B, N], log_std [B, N], extras) with zero mean on padded nodes."""
        mean, log_std, attention = self.module.apply(params, obs.nodes, obs.mask, self.graph(obs.morph_id))
        extras = {"mean": mean, "log_std": log_std}
        if attention is not None:
            extras["attention"] = attention
        return mean, log_std, extras

    def act(self, params, obs, key, deterministic: bool = False):
        """The one inference function: Gaussian sample (or mean) per node, zero on padding."""
        mean, log_std, extras = self.apply(params, obs)
        if deterministic:
            return mean, extras
        noise = jax.random.normal(key, mean.shape)
        return (mean + jnp.exp(log_std) * noise) * obs.mask, extras


def _sweeps(spec: GraphSpec) -> int:
    """SMP passes per direction: the deepest tree of the batch (N where there is no tree)."""
    return _tree_depth(spec.parents) if spec.parents is not None else spec.max_nodes


def _types(spec: GraphSpec) -> tuple[tuple[int, ...], ...]:
    """The batch's distinct rows of node types (static: they select the typed GRU's work)."""
    return tuple(sorted({tuple(int(t) for t in row) for row in spec.node_types}))


def sweep_spec(config: PolicyConfig, env) -> GraphSpec:
    """The graph arrays a run's policy gathers from: its topology's, or for a topology sweep every
    topology's stacked, rows v * K + k holding morphology k under `topology_sweep[v]`. Lane v reads
    its own rows through morph ids offset by v * K (the learners' `graph_lanes`). A transformer
    reads "none" as no mask, so in a sweep that topology's rows attend everywhere, which is the same."""
    if not config.topology_sweep:
        return GraphSpec.from_env(env, config.topology)
    specs = [GraphSpec.from_env(env, t) for t in config.topology_sweep]
    if config.kind == "transformer":
        specs = [
            dataclasses.replace(s, adjacency=s.mask[:, :, None] & s.mask[:, None, :]) if s.topology == "none" else s
            for s in specs
        ]
    return GraphSpec.stacked(specs)


def make_policy(config: PolicyConfig, spec: GraphSpec) -> Policy:
    children = spec.children(config.max_children) if config.kind == "smp" else None
    return Policy(config, spec, _PolicyModule(config, spec.max_nodes, _sweeps(spec), _types(spec)), children)


def frozen_optimizer(
    optimizer: optax.GradientTransformation,
    params,
    frozen: tuple[str, ...],
    sweep: tuple[tuple[str, ...], ...] = (),
    variant: int | jax.Array = 0,
):
    """`optimizer` on every parameter except those under a group named in `frozen`, which
    optax.set_to_zero keeps at their initial values (gradients still flow through them).

    With `sweep` (several frozen sets, one per lane of a run that trains them side by side,
    vmapped) the frozen set is data instead: the optimiser's state holds the lane's `variant`, an
    index into `sweep`, and the gradients of that set's groups are zeroed before `optimizer` sees
    them. Its global-norm clip then measures only the trained groups and Adam's moments of the
    frozen ones stay 0, so their updates are exactly 0: the same steps as `frozen=sweep[variant]`.
    """
    if sweep:
        return optax.chain(_lane_frozen(params, sweep, variant), optimizer)

    def label(path):
        return "frozen" if any(part in frozen for part in path) else "train"

    flat = traverse_util.flatten_dict(params)
    labels = traverse_util.unflatten_dict({path: label(path) for path in flat})
    return optax.multi_transform({"train": optimizer, "frozen": optax.set_to_zero()}, labels)


class LaneFrozenState(NamedTuple):
    variant: jax.Array  # int32 []: which of the sweep's frozen sets this lane trains with


def _lane_frozen(params, sweep: tuple[tuple[str, ...], ...], variant) -> optax.GradientTransformation:
    """Zeroes the gradients of the groups that `sweep[state.variant]` freezes."""
    flat = traverse_util.flatten_dict(params)
    kept = {path: np.array([not any(part in s for part in path) for s in sweep], np.float32) for path in flat}
    kept = traverse_util.unflatten_dict(kept)

    def init(_):
        return LaneFrozenState(jnp.asarray(variant, jnp.int32))

    def update(updates, state, params=None):
        del params
        return jax.tree.map(lambda u, k: u * jnp.asarray(k)[state.variant].astype(u.dtype), updates, kept), state

    return optax.GradientTransformation(init, update)


class _QModule(nn.Module):
    """Twin critics as one vmapped ensemble; each gives a Q per node from [features, action]."""

    config: PolicyConfig
    max_nodes: int
    sweeps: int
    types: tuple[tuple[int, ...], ...] = ()
    ensemble: int = 2

    @nn.compact
    def __call__(self, nodes, mask, graph: Graph, action):
        x = jnp.concatenate([nodes, action[..., None]], -1)
        ens = nn.vmap(
            _Body, variable_axes={"params": 0}, split_rngs={"params": True}, in_axes=None, axis_size=self.ensemble
        )
        q_nodes, _ = ens(self.config, self.max_nodes, self.sweeps, types=self.types, name="q")(x, mask, graph)
        q_nodes = q_nodes[..., 0]  # [ensemble, B, N]
        if self.config.kind == "smp":
            return (q_nodes * mask).sum(-1), q_nodes  # SMP sums per-limb values
        return masked_mean(q_nodes, mask), q_nodes  # Amorpheus: mean over real nodes


class GraphValue(nn.Module):
    """A graph value head: the policy kind's per-node network with one output, masked mean."""

    config: PolicyConfig
    max_nodes: int
    sweeps: int
    types: tuple[tuple[int, ...], ...] = ()

    @nn.compact
    def __call__(self, nodes, mask, graph: Graph):
        y, _ = _Body(self.config, self.max_nodes, self.sweeps, types=self.types, name="body")(nodes, mask, graph)
        return masked_mean(y[..., 0], mask)


def make_graph_value(config: PolicyConfig, spec: GraphSpec) -> GraphValue:
    """Value [B] from the same kind of network as the policy (apply(params, nodes, mask, graph))."""
    return GraphValue(config, spec.max_nodes, _sweeps(spec), _types(spec))


def make_q(config: PolicyConfig, spec: GraphSpec):
    """Twin per-node Q: returns (module, graph_fn); apply(params, nodes, mask, graph, action) ->
    (q [2, B], q_nodes [2, B, N])."""
    policy = make_policy(config, spec)  # for its graph gathering (and SMP's child checks)
    return _QModule(config, spec.max_nodes, _sweeps(spec), _types(spec)), policy.graph
