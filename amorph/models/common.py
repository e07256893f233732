"""What every model sees: the padded graph batch, and the static graph facts it is gathered from.

Shapes: B batch rows, N padded nodes, F features, K morphologies. A model never branches on the
morphology in Python: it reads masks, adjacency and node types gathered by `morph_id`.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from flax import linen as nn

from amorph import graph
from envs.morphology import NODE_TYPES

NUM_NODE_TYPES = len(NODE_TYPES)


@dataclasses.dataclass(frozen=True, eq=False)
class GraphSpec:
    """Host-side, per-morphology graph arrays of a batch under one topology."""

    adjacency: np.ndarray  # [K, N, N] bool, adj[k, r, s]: s sends to r
    node_types: np.ndarray  # [K, N] int32 index into NODE_TYPES
    mask: np.ndarray  # [K, N] bool
    parents: np.ndarray | None  # [K, N] int32 tree parents (-1 root/padding), tree topologies only
    feature_size: int
    topology: str
    names: tuple[str, ...] = ()  # the morphologies' names, for errors

    @classmethod
    def from_env(cls, env, topology: str = "morphology") -> GraphSpec:
        return cls.from_morphologies(env.morphologies, topology, env.max_nodes, env.feature_size)

    @classmethod
    def from_morphologies(cls, morphs, topology: str, max_nodes: int, feature_size: int) -> GraphSpec:
        g = graph.padded(morphs, topology, max_nodes)
        names = tuple(m.name for m in morphs)
        return cls(g["adjacency"], g["node_types"], g["mask"], g["parents"], feature_size, topology, names)

    @classmethod
    def stacked(cls, specs: list[GraphSpec]) -> GraphSpec:
        """Specs of one batch under several topologies as one: rows v * K + k hold morphology k
        under specs[v] (parents only where every topology is a tree)."""
        parents = None if any(s.parents is None for s in specs) else np.concatenate([s.parents for s in specs])
        return cls(
            np.concatenate([s.adjacency for s in specs]),
            np.concatenate([s.node_types for s in specs]),
            np.concatenate([s.mask for s in specs]),
            parents,
            specs[0].feature_size,
            ",".join(s.topology for s in specs),
            tuple(f"{name} ({s.topology})" for s in specs for name in s.names),
        )

    @property
    def max_nodes(self) -> int:
        return self.mask.shape[1]

    def children(self, max_children: int) -> np.ndarray:
        """[K, N, C] int32 child indices per node, -1 padded; a ValueError if a node has more."""
        if self.parents is None:
            raise ValueError(f"SMP needs a tree; topology {self.topology!r} is not one")
        k, n = self.parents.shape
        out = np.full((k, n, max_children), -1, np.int32)
        for m in range(k):
            for node in range(n):
                kids = np.nonzero((self.parents[m] == node) & self.mask[m])[0]
                if len(kids) > max_children:
                    name = self.names[m] if self.names else f"morphology {m}"
                    raise ValueError(
                        f"{name}: node {node} has {len(kids)} children under topology {self.topology!r}; "
                        f"this SMP model was built for at most {max_children} (raise policy.max_children)"
                    )
                out[m, node, : len(kids)] = kids
        return out


def ortho(gain: float = 1.0):
    return nn.initializers.orthogonal(gain)


def bias(value: float = 0.01):
    return nn.initializers.constant(value)


class MLP(nn.Module):
    """Dense layers with tanh between them (and after the last where `final_act`)."""

    sizes: tuple[int, ...]
    final_act: bool = True
    last_gain: float = 1.0

    @nn.compact
    def __call__(self, x):
        for i, size in enumerate(self.sizes):
            last = i == len(self.sizes) - 1
            x = nn.Dense(size, kernel_init=ortho(self.last_gain if last else 1.0), bias_init=bias())(x)
            if not last or self.final_act:
                x = jnp.tanh(x)
        return x


def masked_mean(x: jax.Array, mask: jax.Array, axis: int | None = -1) -> jax.Array:
    """Mean of x over `axis` (None: all of it) where mask is True (x and mask broadcast); 0 where
    nothing is real."""
    mask = mask.astype(x.dtype)
    return (x * mask).sum(axis) / jnp.maximum(mask.sum(axis), 1.0)
