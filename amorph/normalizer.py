"""Running mean and variance of node features over real nodes only (padding never counts).

Two layouts. Pooled (`Normalizer.create(F)`): one mean and variance per feature index, over every
real node of every type. Per node type (`Normalizer.create(F, groups=T)`): one per (type, feature),
each node folded into and scaled by its own type's statistics, so that a feature index that means
different things on different node types (the `nervenet` scheme: a root's velocity where a joint has
a contact force) is not scaled by the other type's spread. Types are global (envs.morphology's
NODE_TYPES), so the statistics carry over to robots of other sizes; a type never seen keeps mean 0
and variance 1.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct

from amorph.algos.common import psum


@struct.dataclass
class Normalizer:
    mean: jax.Array  # [F] pooled, or [T, F] per node type
    var: jax.Array  # [F] or [T, F]
    count: jax.Array  # [] or [T] real nodes seen

    @classmethod
    def create(cls, features: int, groups: int = 0) -> Normalizer:
        """Pooled statistics (groups 0), or one set per node type (groups: the number of types)."""
        if groups < 0:
            raise ValueError(f"groups must be >= 0, got {groups}")
        lead = (groups,) if groups else ()
        return cls(jnp.zeros(lead + (features,)), jnp.ones(lead + (features,)), jnp.zeros(lead))

    @property
    def grouped(self) -> bool:
        return self.mean.ndim == 2

    def _groups(self, groups: jax.Array | None, shape) -> jax.Array:
        if not self.grouped:
            return jnp.zeros(shape, jnp.int32)
        if groups is None:
            raise ValueError("a per-node-type normaliser needs each node's type (groups)")
        return jnp.broadcast_to(groups, shape)

    def update(
        self, nodes: jax.Array, mask: jax.Array, axis_name: str | None = None, groups: jax.Array | None = None
    ) -> Normalizer:
        """Fold in nodes [..., N, F] where mask [..., N] (Chan et al.'s parallel update), each node
        into its type's statistics (`groups` [..., N]) where they are per type; with `axis_name`,
        the batch is the union of every device's nodes."""
        mean, var, count = (
            (self.mean, self.var, self.count) if self.grouped else (self.mean[None], self.var[None], self.count[None])
        )
        x = nodes.reshape(-1, nodes.shape[-1])
        g = self._groups(groups, mask.shape).reshape(-1)
        w = jax.nn.one_hot(g, mean.shape[0], dtype=x.dtype) * mask.reshape(-1, 1).astype(x.dtype)  # [M, T]
        n = psum(w.sum(0), axis_name)  # [T]
        # sums as products and adds, not matmuls, which a GPU may take at reduced (TF32) precision
        batch_mean = psum((w[:, :, None] * x[:, None]).sum(0), axis_name) / jnp.maximum(n, 1.0)[:, None]
        spread = jnp.square(x - batch_mean[g])
        batch_var = psum((w[:, :, None] * spread[:, None]).sum(0), axis_name) / jnp.maximum(n, 1.0)[:, None]
        total = count + n
        delta = batch_mean - mean
        share = (n / jnp.maximum(total, 1.0))[:, None]
        new_mean = mean + delta * share
        m2 = var * count[:, None] + batch_var * n[:, None] + jnp.square(delta) * (count * share[:, 0])[:, None]
        new_var = jnp.where(total[:, None] > 0, m2 / jnp.maximum(total, 1.0)[:, None], 1.0)
        if not self.grouped:
            return Normalizer(new_mean[0], new_var[0], total[0])
        return Normalizer(new_mean, new_var, total)

    def __call__(self, nodes: jax.Array, mask: jax.Array, clip: float = 5.0, groups: jax.Array | None = None):
        """nodes [..., N, F] scaled by their statistics (their type's, where per type), clipped to
        +-clip, zero on padding."""
        if self.grouped:
            g = self._groups(groups, mask.shape)
            mean, var = self.mean[g], self.var[g]
        else:
            mean, var = self.mean, self.var
        z = (nodes - mean) / jnp.sqrt(var + 1e-8)
        return jnp.clip(z, -clip, clip) * mask[..., None]
