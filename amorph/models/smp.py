"""Shared Modular Policies: bottom-up then top-down message passing on a tree (thesis ch. 6).

    up_i   = MLP_up([x_i, up_c1, ..., up_cC])        children's messages concatenated, zero-padded
    down_i = MLP_down([up_i, down_parent(i)])        the root reads zeros for its parent
    y_i    = MLP_out(down_i)

Both passes run as N synchronous sweeps over all nodes, which equals the sequential tree order
once N >= the tree's depth. The concatenation fixes C = `max_children`; a robot with more
children per node than that cannot be acted on (GraphSpec.children raises).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import linen as nn

from amorph.models.common import MLP


def _gather_nodes(x: jax.Array, index: jax.Array) -> jax.Array:
    """x [B, N, H], index [B, N, C] (-1 = none) -> [B, N, C, H] with zeros where index is -1."""
    got = jnp.take_along_axis(x[:, None], jnp.maximum(index, 0)[..., None], axis=2)
    return jnp.where(index[..., None] >= 0, got, 0.0)


class SMP(nn.Module):
    """Per-node outputs [B, N, out]; `children` [B, N, C], `parents` [B, N] (-1 for none)."""

    message: int = 32
    hidden: int = 64
    out: int = 1
    sweeps: int | None = None  # passes per direction; the tree depth is enough (default N)

    @nn.compact
    def __call__(self, nodes, mask, children, parents):
        b, n, _ = nodes.shape
        up_mlp = MLP((self.hidden, self.message), name="up")
        down_mlp = MLP((self.hidden, self.message), name="down")
        up = jnp.zeros((b, n, self.message), nodes.dtype)
        sweeps = self.sweeps or n
        for _ in range(sweeps):
            kids = _gather_nodes(up, children).reshape(b, n, -1)
            up = up_mlp(jnp.concatenate([nodes, kids], -1)) * mask[..., None]
        down = jnp.zeros_like(up)
        for _ in range(sweeps):
            parent = _gather_nodes(down, parents[..., None])[:, :, 0]
            down = down_mlp(jnp.concatenate([up, parent], -1)) * mask[..., None]
        y = MLP((self.hidden, self.out), final_act=False, name="decoder")(down)
        return y * mask[..., None]
