"""NerveNet's gated graph network (thesis chapter 5) over the padded graph batch.

    h0 = [tanh(Dense32(x)), type_embedding32]                    encoder   [B, N, 64]
    repeat T times:
        m_s   = MLP_64-64-64(h_s)                                 messages  (source node only)
        agg_r = mean over real incoming edges s->r of m_s          (0 for a node with none)
        h_r   = GRU_type(r)(agg_r, h_r)                            updater   (one GRU per node type)
    mean_r = MLP_64-64-1(h_r)                                      decoder

Parameters are grouped by the top-level names "encoder", "embedding", "messages", "updater",
"decoder" so that Snowflake can freeze any subset (amorph.models.freeze).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
from flax import linen as nn

from amorph.models.common import MLP, NUM_NODE_TYPES, bias, ortho


def aggregate_mean(messages: jax.Array, adjacency: jax.Array, mask: jax.Array) -> jax.Array:
    """[B, N, H] mean over senders of each receiver; padded senders never contribute.

    adjacency [B, N, N] (adj[b, r, s]), mask [B, N].
    """
    adj = (adjacency & mask[:, None, :] & mask[:, :, None]).astype(messages.dtype)
    degree = adj.sum(-1, keepdims=True)
    return jnp.einsum("brs,bsh->brh", adj, messages) / jnp.maximum(degree, 1.0)


class TypedGRU(nn.Module):
    """A GRU cell whose weights depend on the node type: [B, N, H] inputs and state."""

    hidden: int
    num_types: int = NUM_NODE_TYPES

    @nn.compact
    def __call__(self, inputs, state, types):
        one_hot = jax.nn.one_hot(types, self.num_types, dtype=inputs.dtype)  # [B, N, T]
        h = self.hidden

        def gates(name, x):
            """Gate pre-activations of every type's weights, then each node's own type."""
            shape = (self.num_types, x.shape[-1], 3 * h)
            w = self.param(name, lambda k, s: jax.vmap(lambda kk: ortho()(kk, s[1:]))(jax.random.split(k, s[0])), shape)
            return jnp.einsum("bnto,bnt->bno", jnp.einsum("bni,tio->bnto", x, w), one_hot)

        b = jnp.einsum("bnt,to->bno", one_hot, self.param("bias", bias(), (self.num_types, 3 * h)))
        gi = gates("input_kernel", inputs) + b
        gh = gates("hidden_kernel", state)
        r = jax.nn.sigmoid(gi[..., :h] + gh[..., :h])
        z = jax.nn.sigmoid(gi[..., h : 2 * h] + gh[..., h : 2 * h])
        n = jnp.tanh(gi[..., 2 * h :] + r * gh[..., 2 * h :])
        return (1.0 - z) * n + z * state


class NerveNet(nn.Module):
    """Per-node outputs [B, N, out] of the gated GNN; padded rows are zero."""

    steps: int = 4
    hidden: int = 64
    out: int = 1
    decoder_gain: float = 1.0

    @nn.compact
    def __call__(self, nodes, mask, adjacency, types):
        enc = MLP((self.hidden // 2,), name="encoder")(nodes)
        emb = nn.Embed(NUM_NODE_TYPES, self.hidden - self.hidden // 2, name="embedding")(types)
        h = jnp.concatenate([enc, emb], -1) * mask[..., None]
        messages = MLP((self.hidden, self.hidden, self.hidden), name="messages")
        gru = TypedGRU(self.hidden, name="updater")
        for _ in range(self.steps):
            agg = aggregate_mean(messages(h), adjacency, mask)
            h = gru(agg, h, types) * mask[..., None]
        y = MLP((self.hidden, self.out), final_act=False, last_gain=self.decoder_gain, name="decoder")(h)
        return y * mask[..., None]
