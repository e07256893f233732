"""Running mean and variance of node features over real nodes only (padding never counts)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import struct

from amorph.algos.common import psum


@struct.dataclass
class Normalizer:
    mean: jax.Array  # [F]
    var: jax.Array  # [F]
    count: jax.Array  # [] number of real nodes seen

    @classmethod
    def create(cls, features: int) -> Normalizer:
        return cls(jnp.zeros(features), jnp.ones(features), jnp.zeros(()))

    def update(self, nodes: jax.Array, mask: jax.Array, axis_name: str | None = None) -> Normalizer:
        """Fold in nodes [..., N, F] where mask [..., N] (Chan et al.'s parallel update); with
        `axis_name`, the batch is the union of every device's nodes."""
        x = nodes.reshape(-1, nodes.shape[-1])
        w = mask.reshape(-1, 1).astype(x.dtype)
        n = psum(w.sum(), axis_name)
        batch_mean = psum((x * w).sum(0), axis_name) / jnp.maximum(n, 1.0)
        batch_var = psum((jnp.square(x - batch_mean) * w).sum(0), axis_name) / jnp.maximum(n, 1.0)
        total = self.count + n
        delta = batch_mean - self.mean
        mean = self.mean + delta * n / jnp.maximum(total, 1.0)
        m2 = self.var * self.count + batch_var * n + jnp.square(delta) * self.count * n / jnp.maximum(total, 1.0)
        var = jnp.where(total > 0, m2 / jnp.maximum(total, 1.0), 1.0)
        return Normalizer(mean, var, total)

    def __call__(self, nodes: jax.Array, mask: jax.Array, clip: float = 5.0) -> jax.Array:
        z = (nodes - self.mean) / jnp.sqrt(self.var + 1e-8)
        return jnp.clip(z, -clip, clip) * mask[..., None]
