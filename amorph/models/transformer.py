"""Amorpheus: a transformer over the limbs of a robot (thesis chapter 6).

    z0 = Dense128(x) * sqrt(128)                       no positional encoding
    3 x post-norm layers:  z = LN(z + MHA(z));  z = LN(z + FF256_relu(z))
    z  = LN(z)                                          final LayerNorm
    y  = Dense_out([z, x])                              decoder on output + raw features

Attention never looks at padded nodes (key-padding mask); with `attend_to` (an adjacency) a node
attends only to its graph neighbours and itself, the topology ablation of the transformer.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import linen as nn


class Attention(nn.Module):
    d_model: int
    heads: int

    @nn.compact
    def __call__(self, z, allowed):
        """z [B, N, D], allowed [B, N(query), N(key)] bool -> (out [B, N, D], weights [B, H, N, N])."""
        dh = self.d_model // self.heads
        qkv = nn.DenseGeneral((3, self.heads, dh), name="qkv")(z)  # [B, N, 3, H, dh]
        q, k, v = qkv[:, :, 0], qkv[:, :, 1], qkv[:, :, 2]
        logits = jnp.einsum("bqhd,bkhd->bhqk", q, k) / jnp.sqrt(dh)
        logits = jnp.where(allowed[:, None], logits, -1e9)
        weights = jax.nn.softmax(logits, axis=-1)
        out = jnp.einsum("bhqk,bkhd->bqhd", weights, v)
        return nn.DenseGeneral(self.d_model, axis=(-2, -1), name="out")(out), weights


class Transformer(nn.Module):
    """Per-node outputs [B, N, out] and per-layer attention weights [L, B, H, N, N]."""

    d_model: int = 128
    heads: int = 2
    layers: int = 3
    ff: int = 256
    out: int = 1

    @nn.compact
    def __call__(self, nodes, mask, attend_to=None):
        allowed = mask[:, None, :] & mask[:, :, None]
        allowed |= jnp.eye(mask.shape[1], dtype=bool)[None]  # padded queries attend to themselves
        if attend_to is not None:
            allowed &= attend_to | jnp.eye(mask.shape[1], dtype=bool)[None]
        z = nn.Dense(self.d_model, name="encoder")(nodes) * jnp.sqrt(self.d_model)
        maps = []
        for i in range(self.layers):
            a, w = Attention(self.d_model, self.heads, name=f"attention_{i}")(z, allowed)
            z = nn.LayerNorm(name=f"norm_a_{i}")(z + a)
            f = nn.Dense(self.d_model, name=f"ff2_{i}")(nn.relu(nn.Dense(self.ff, name=f"ff1_{i}")(z)))
            z = nn.LayerNorm(name=f"norm_f_{i}")(z + f)
            maps.append(w)
        z = nn.LayerNorm(name="final_norm")(z)
        y = nn.Dense(self.out, name="decoder")(jnp.concatenate([z, nodes], -1))
        return y * mask[..., None], jnp.stack(maps)
