"""PPO as one pure, jitted update over the whole multi-morphology batch.

    update(state):
      rollout    lax.scan over `rollout` control steps: normalise -> act -> value -> env.step
      gae        reverse lax.scan; bootstrap through truncation, not through termination
      optimise   lax.scan over epochs x (shuffled) minibatches of the flattened rollout
Multi-task loss is unitary scalarisation: one mean over all samples of all morphologies.
"""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

import jax
import jax.numpy as jnp
import optax
from flax import linen as nn
from flax import struct

from amorph.algos.common import action_mask, device_keys, episode_metrics, kept_graph, lane_graph, pmean
from amorph.models import Policy, frozen_optimizer, make_graph_value
from amorph.models.common import MLP, NUM_NODE_TYPES
from amorph.normalizer import Normalizer
from envs.batch import GraphObs

# How the running observation normaliser groups nodes: per node type (a root's height and a joint's
# angle are scaled apart), or pooled over every node of every type.
OBS_NORMS = ("node_type", "feature")


@dataclasses.dataclass(frozen=True)
class PPOConfig:
    num_envs: int = 16  # environments per morphology
    rollout: int = 64  # control steps per environment per update
    epochs: int = 10  # passes over each rollout
    minibatches: int = 8  # minibatches per epoch
    clip: float = 0.1  # ratio clip epsilon
    lr: float = 3e-4  # Adam learning rate, decayed linearly to 0 over training
    gamma: float = 0.99  # discount
    lam: float = 0.95  # GAE lambda
    max_grad_norm: float = 5.0  # global-norm gradient clip
    entropy: float = 0.0  # entropy bonus weight
    value_coef: float = 0.5  # value-loss weight
    obs_clip: float = 5.0  # normalised observations are clipped to +-obs_clip
    value: str = "mlp"  # critic: "mlp" on the flat observation, or "graph" (the policy's network kind)
    obs_norm: str = "node_type"  # observation statistics per node type, or "feature": pooled over all nodes
    # What a saved config.json that predates a field ran with (amorph.config.from_dict): runs
    # before per-type statistics pooled every node's features.
    SAVED_BEFORE: typing.ClassVar[dict] = {"obs_norm": "feature"}

    def __post_init__(self):
        for name in ("num_envs", "rollout", "epochs", "minibatches"):
            if getattr(self, name) < 1:
                raise ValueError(f"ppo.{name} must be >= 1, got {getattr(self, name)}")
        if not 0 < self.clip < 1:
            raise ValueError(f"ppo.clip must be in (0, 1), got {self.clip}")
        if not (0 < self.gamma <= 1 and 0 <= self.lam <= 1):
            raise ValueError("ppo.gamma must be in (0, 1] and ppo.lam in [0, 1]")
        if self.value not in ("mlp", "graph"):
            raise ValueError(f"ppo.value must be 'mlp' or 'graph', got {self.value!r}")
        if self.lr <= 0:
            raise ValueError(f"ppo.lr must be > 0, got {self.lr}")
        if self.obs_norm not in OBS_NORMS:
            raise ValueError(f"ppo.obs_norm must be one of {', '.join(OBS_NORMS)}, got {self.obs_norm!r}")


class ValueMLP(nn.Module):
    """PPO critic on the flat padded observation (as NerveNet and Snowflake used)."""

    @nn.compact
    def __call__(self, nodes, mask, graph=None):
        flat = (nodes * mask[..., None]).reshape(nodes.shape[0], -1)
        return MLP((64, 64, 1), final_act=False)(flat)[:, 0]


@struct.dataclass
class TrainState:
    params: Any  # {"policy": ..., "value": ...}
    opt_state: Any
    normalizer: Normalizer
    env_state: Any  # brax State of the batch
    key: jax.Array
    update: jax.Array  # [] int32 updates done
    env_steps: jax.Array  # [] int32 environment steps done


@struct.dataclass
class Rollout:
    obs: jax.Array  # [T, B, N, F] normalised
    mask: jax.Array  # [T, B, N]
    morph_id: jax.Array  # [T, B]
    action: jax.Array  # [T, B, N]
    logp: jax.Array  # [T, B]
    mean: jax.Array  # [T, B, N] the acting policy's Gaussian (Table 5.1's KL starts from it)
    log_std: jax.Array  # [T, B, N]
    value: jax.Array  # [T, B]
    reward: jax.Array  # [T, B]
    done: jax.Array  # [T, B]
    truncation: jax.Array  # [T, B]
    final_value: jax.Array  # [T, B] V of the observation before an auto-reset
    final_return: jax.Array  # [T, B] return of an episode that ended here
    final_length: jax.Array  # [T, B] its length in control steps


def gaussian_logp(action, mean, log_std, mask) -> jax.Array:
    """[B] log-density of per-node Gaussians summed over masked nodes."""
    z = (action - mean) / jnp.exp(log_std)
    per_node = -0.5 * jnp.square(z) - log_std - 0.5 * jnp.log(2 * jnp.pi)
    return (per_node * mask).sum(-1)


def flattened(ro: Rollout, **more: jax.Array) -> dict:
    """The rollout's fields that the loss reads (and `more` of the same [T, B] shape), as
    [T * B, ...] samples."""
    keys = ("obs", "mask", "morph_id", "action", "logp", "mean", "log_std")
    fields = {k: getattr(ro, k) for k in keys} | more
    return {k: x.reshape((-1,) + x.shape[2:]) for k, x in fields.items()}


def gaussian_kl(mean_p, log_std_p, mean_q, log_std_q, mask) -> jax.Array:
    """[B] KL(p || q) of per-node Gaussians, summed over masked nodes."""
    var_ratio = jnp.exp(2 * (log_std_p - log_std_q))
    gap = jnp.square((mean_p - mean_q) / jnp.exp(log_std_q))
    per_node = 0.5 * (var_ratio + gap - 1.0) - (log_std_p - log_std_q)
    return (per_node * mask).sum(-1)


def compute_gae(reward, value, done, truncation, final_value, last_value, gamma, lam):
    """Advantages and returns [T, B].

    At a terminal step nothing is bootstrapped; at a truncated step the value of the final
    observation (before the auto-reset) is; otherwise the value of the next step.
    """
    next_value = jnp.concatenate([value[1:], last_value[None]], 0)
    bootstrap = jnp.where(done > 0, truncation * final_value, next_value)
    delta = reward + gamma * bootstrap - value

    def back(carry, x):
        d, delta_t = x
        adv = delta_t + gamma * lam * (1.0 - d) * carry
        return adv, adv

    _, adv = jax.lax.scan(back, jnp.zeros_like(last_value), (done, delta), reverse=True)
    return adv, adv + value


def clipped_surrogate(ratio: jax.Array, advantage: jax.Array, clip: float) -> jax.Array:
    """Mean of min(r A, clip(r, 1 - eps, 1 + eps) A): PPO's objective, to be maximised."""
    return jnp.minimum(ratio * advantage, jnp.clip(ratio, 1 - clip, 1 + clip) * advantage).mean()


def type_table(policy: Policy) -> jax.Array:
    """[K, N] the node types (NODE_TYPES index) of the policy's batch, by morphology id."""
    return jnp.asarray(policy.spec.node_types)


def normalized(normalizer: Normalizer, clip: float, node_types: jax.Array, obs: GraphObs) -> GraphObs:
    """What a PPO policy sees: node features through the running normaliser, clipped to +-clip;
    `node_types` [K, N] are the batch's types by morphology (read where the normaliser is per type)."""
    return obs.replace(nodes=normalizer(obs.nodes, obs.mask, clip, node_types[obs.morph_id]))


def ppo_loss(params, policy: Policy, value_fn, batch: dict, config: PPOConfig):
    """Clipped surrogate + value loss - entropy bonus; returns (loss, metrics)."""
    obs = GraphObs(batch["obs"], batch["mask"], batch["morph_id"])
    mean, log_std, _ = policy.apply(params["policy"], obs)
    amask = action_mask(policy.spec, obs)
    logp = gaussian_logp(batch["action"], mean, log_std, amask)
    log_ratio = logp - batch["logp"]
    ratio = jnp.exp(log_ratio)
    policy_loss = -clipped_surrogate(ratio, batch["advantage"], config.clip)
    value = value_fn(params["value"], obs)
    value_loss = 0.5 * jnp.square(value - batch["return"]).mean()
    entropy = ((0.5 + 0.5 * jnp.log(2 * jnp.pi) + log_std) * amask).sum(-1).mean()
    loss = policy_loss + config.value_coef * value_loss - config.entropy * entropy
    metrics = {
        "policy_loss": policy_loss,
        "value_loss": value_loss,
        "entropy": entropy,
        "approx_kl": ((ratio - 1) - log_ratio).mean(),  # to the params this minibatch step starts from
        "clip_fraction": (jnp.abs(ratio - 1) > config.clip).mean(),
    }
    return loss, metrics


class PPO:
    """Binds an environment batch, a policy and a config into init / update functions.

    With `axis_name` (data parallelism, see amorph.algos.common) `env` is one device's share and
    gradients, normaliser statistics and metrics are averaged over `num_devices` devices.
    """

    # logged per update; approx_kl and clip_fraction are means over the update's minibatch steps,
    # policy_kl is the whole update's move (thesis Table 5.1, figure 5.11)
    LOSSES = ("policy_loss", "value_loss", "entropy", "approx_kl", "policy_kl", "clip_fraction")
    SHOWN = ("policy_kl", "clip_fraction")  # on the progress line

    def __init__(
        self,
        env,
        policy: Policy,
        config: PPOConfig,
        total_steps: int,
        frozen: tuple[str, ...] = (),
        axis_name: str | None = None,
        num_devices: int = 1,
        frozen_sweep: tuple[tuple[str, ...], ...] = (),
        graph_lanes: bool = False,
    ):
        self.env, self.policy, self.config = env, policy, config
        self.value_module = ValueMLP() if config.value == "mlp" else make_graph_value(policy.config, policy.spec)
        self.local_steps = env.batch_size * config.rollout
        if self.local_steps % config.minibatches:
            raise ValueError(f"ppo.minibatches={config.minibatches} must divide the rollout size {self.local_steps}")
        self.steps_per_update = self.local_steps * num_devices
        self.num_updates = max(1, total_steps // self.steps_per_update)
        self.frozen, self.frozen_sweep = frozen, frozen_sweep  # a sweep: `init`'s variant picks the set
        # a topology sweep: `init`'s variant picks the lane's graph, the policy's spec holding every
        # topology's rows (models.sweep_spec); its observations carry morph ids offset to them
        self.graph_lanes = graph_lanes
        self.axis_name = axis_name

    def _optimizer(self, params, variant: int | jax.Array = 0):
        c = self.config
        schedule = optax.linear_schedule(c.lr, 0.0, self.num_updates * c.epochs * c.minibatches)
        base = optax.chain(optax.clip_by_global_norm(c.max_grad_norm), optax.adam(schedule))
        return frozen_optimizer(base, params, self.frozen, self.frozen_sweep, variant)

    def value_fn(self, params, obs):
        """[B] state values of (normalised) observations."""
        return self.value_module.apply(params, obs.nodes, obs.mask, self.policy.graph(obs.morph_id))

    def node_types(self, obs: GraphObs) -> jax.Array:
        """[B, N] each node's type (NODE_TYPES index), what a per-type normaliser groups by."""
        return type_table(self.policy)[obs.morph_id]

    def normalize(self, normalizer: Normalizer, obs: GraphObs) -> GraphObs:
        """What the policy sees: node features through the running normaliser."""
        return normalized(normalizer, self.config.obs_clip, type_table(self.policy), obs)

    def policy_input(self, state: TrainState, policy: Policy | None = None):
        """obs -> what the trained policy acts on (eval.py, rendering); a pytree holding the
        normaliser, so a jitted rollout takes it as an argument, not as constants of its program; its
        function is one for all learners, so one rollout serves every seed's checkpoint. `policy`:
        the one that acts, where its batch is not the training one (zero-shot), whose node types
        the observations' morphology ids index."""
        types = type_table(policy or self.policy)
        return jax.tree_util.Partial(normalized, state.normalizer, self.config.obs_clip, types)

    def init(
        self, key: jax.Array, device: int | jax.Array = 0, variant: int | jax.Array = 0, env_state=None
    ) -> TrainState:
        """Parameters from `key` (the same on every device); environments and sampling from `key`
        folded with the device index; `variant`: the lane's frozen set or graph in a sweep."""
        k_pi, k_v = jax.random.split(key)
        k_env, k_run = device_keys(key, device)
        if env_state is None:  # else the reset of k_env, made by the caller (Lifted.init)
            env_state = jax.jit(self.env.reset)(k_env)  # jitted even when init runs eagerly (see Lifted.init)
        if self.graph_lanes:
            env_state = lane_graph(env_state, variant, len(self.env.morphologies))
        obs = env_state.obs
        params = {
            "policy": self.policy.init(k_pi, obs),
            "value": self.value_module.init(k_v, obs.nodes, obs.mask, self.policy.graph(obs.morph_id)),
        }
        groups = NUM_NODE_TYPES if self.config.obs_norm == "node_type" else 0
        normalizer = Normalizer.create(self.env.feature_size, groups)
        opt_state = self._optimizer(params, variant).init(params)
        zero = jnp.zeros((), jnp.int32)
        return TrainState(params, opt_state, normalizer, env_state, k_run, zero, zero)

    def _rollout(self, state: TrainState, key):
        config = self.config

        def one_step(carry, key):
            env_state, normalizer = carry
            obs = env_state.obs
            types = self.node_types(obs)
            normalizer = normalizer.update(obs.nodes, obs.mask, self.axis_name, types)
            nobs = self.normalize(normalizer, obs)
            action, extras = self.policy.act(state.params["policy"], nobs, key)
            logp = gaussian_logp(action, extras["mean"], extras["log_std"], action_mask(self.policy.spec, nobs))
            value = self.value_fn(state.params["value"], nobs)
            nxt = self.env.step(env_state, action)
            if self.graph_lanes:
                nxt = kept_graph(env_state, nxt)
            final = normalizer(nxt.info["last_obs"], obs.mask, config.obs_clip, types)
            record = Rollout(
                obs=nobs.nodes,
                mask=obs.mask,
                morph_id=obs.morph_id,
                action=action,
                logp=logp,
                mean=extras["mean"],
                log_std=extras["log_std"],
                value=value,
                reward=nxt.reward,
                done=nxt.done,
                truncation=nxt.info["truncation"],
                final_value=self.value_fn(state.params["value"], obs.replace(nodes=final)),
                final_return=nxt.info["final_return"],
                final_length=nxt.info["final_length"].astype(jnp.float32),
            )
            return (nxt, normalizer), record

        keys = jax.random.split(key, config.rollout)
        (env_state, normalizer), rollout = jax.lax.scan(one_step, (state.env_state, state.normalizer), keys)
        return env_state, normalizer, rollout

    def _policy_kl(self, params, flat: dict) -> jax.Array:
        """KL from the policy that collected the batch to `params`, mean over the batch's samples
        (thesis Table 5.1), computed a minibatch at a time."""
        c = self.config

        def chunk(batch):
            obs = GraphObs(batch["obs"], batch["mask"], batch["morph_id"])
            mean, log_std, _ = self.policy.apply(params["policy"], obs)
            amask = action_mask(self.policy.spec, obs)
            return gaussian_kl(batch["mean"], batch["log_std"], mean, log_std, amask).mean()

        keys = ("obs", "mask", "morph_id", "mean", "log_std")
        batches = {k: flat[k].reshape((c.minibatches, -1) + flat[k].shape[1:]) for k in keys}
        return jax.lax.map(chunk, batches).mean()

    def update(self, state: TrainState) -> tuple[TrainState, dict]:
        """One PPO update; metrics hold losses, KL, clipped fraction and per-morphology returns."""
        c = self.config
        key, k_roll, k_perm = jax.random.split(state.key, 3)
        env_state, normalizer, ro = self._rollout(state, k_roll)
        last_obs = normalizer(env_state.obs.nodes, env_state.obs.mask, c.obs_clip, self.node_types(env_state.obs))
        last_value = self.value_fn(state.params["value"], env_state.obs.replace(nodes=last_obs))
        adv, ret = compute_gae(ro.reward, ro.value, ro.done, ro.truncation, ro.final_value, last_value, c.gamma, c.lam)
        flat = flattened(ro, advantage=adv, **{"return": ret})
        adv_mean = pmean(flat["advantage"].mean(), self.axis_name)
        adv_var = pmean(jnp.square(flat["advantage"] - adv_mean).mean(), self.axis_name)
        flat["advantage"] = (flat["advantage"] - adv_mean) / (jnp.sqrt(adv_var) + 1e-8)
        optimizer = self._optimizer(state.params)
        grad_fn = jax.value_and_grad(ppo_loss, has_aux=True)

        def minibatch_step(carry, batch):
            params, opt_state = carry
            (_, metrics), grads = grad_fn(params, self.policy, self.value_fn, batch, c)
            grads = pmean(grads, self.axis_name)
            updates, opt_state = optimizer.update(grads, opt_state, params)
            return (optax.apply_updates(params, updates), opt_state), metrics

        def epoch(carry, key):
            perm = jax.random.permutation(key, self.local_steps)
            batches = jax.tree.map(lambda x: x[perm].reshape((c.minibatches, -1) + x.shape[1:]), flat)
            return jax.lax.scan(minibatch_step, carry, batches)

        (params, opt_state), metrics = jax.lax.scan(
            epoch, (state.params, state.opt_state), jax.random.split(k_perm, c.epochs)
        )
        metrics = jax.tree.map(jnp.mean, metrics)
        metrics["policy_kl"] = self._policy_kl(params, flat)
        metrics = pmean(metrics, self.axis_name)
        metrics.update(episode_metrics(self.env, ro.done, ro.final_return, ro.final_length, ro.reward, self.axis_name))
        new_state = TrainState(
            params,
            opt_state,
            normalizer,
            env_state,
            key,
            state.update + 1,
            state.env_steps + self.steps_per_update,
        )
        return new_state, metrics
