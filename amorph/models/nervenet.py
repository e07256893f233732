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
import numpy as np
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
    """A GRU cell whose weights depend on the node type: [B, N, H] inputs and state.

    `type_rows` holds the batch's distinct rows of node types (one per morphology shape, known on
    the host; empty: unknown). The gate weights are applied one of two exact ways, whichever does
    less work: per distinct row (each node position with its own type's weights, one batched
    matmul per row, kept on the rows that match), or per type present (every node under that
    type's weights, kept where the node has it). Without rows, every one of the 11 types."""

    hidden: int
    num_types: int = NUM_NODE_TYPES
    type_rows: tuple[tuple[int, ...], ...] = ()

    @nn.compact
    def __call__(self, inputs, state, types):
        h = self.hidden
        rows = [np.asarray(row, np.int32) for row in self.type_rows]
        present = sorted({int(t) for row in rows for t in row}) if rows else range(self.num_types)

        def gates(name, x):
            """Gate pre-activations under each node's own type's weights."""
            shape = (self.num_types, x.shape[-1], 3 * h)
            w = self.param(name, lambda k, s: jax.vmap(lambda kk: ortho()(kk, s[1:]))(jax.random.split(k, s[0])), shape)
            if rows and len(rows) < len(present):
                per_row = [jnp.einsum("bni,nio->bno", x, w[row]) for row in rows]
                if len(rows) == 1:
                    return per_row[0]
                hits = [jnp.all(types == row, -1)[:, None, None].astype(x.dtype) for row in rows]
                return sum(hit * y for hit, y in zip(hits, per_row, strict=True))
            return sum((types == t)[..., None].astype(x.dtype) * (x @ w[t]) for t in present)

        b = jnp.take(self.param("bias", bias(), (self.num_types, 3 * h)), types, axis=0)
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
    type_rows: tuple[tuple[int, ...], ...] = ()  # the batch's distinct node-type rows (TypedGRU)

    @nn.compact
    def __call__(self, nodes, mask, adjacency, types):
        enc = MLP((self.hidden // 2,), name="encoder")(nodes)
        emb = nn.Embed(NUM_NODE_TYPES, self.hidden - self.hidden // 2, name="embedding")(types)
        h = jnp.concatenate([enc, emb], -1) * mask[..., None]
        messages = MLP((self.hidden, self.hidden, self.hidden), name="messages")
        gru = TypedGRU(self.hidden, type_rows=self.type_rows, name="updater")
        for _ in range(self.steps):
            agg = aggregate_mean(messages(h), adjacency, mask)
            h = gru(agg, h, types) * mask[..., None]
        y = MLP((self.hidden, self.out), final_act=False, last_gain=self.decoder_gain, name="decoder")(h)
        return y * mask[..., None]
