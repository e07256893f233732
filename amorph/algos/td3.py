"""TD3 over the whole multi-morphology batch, with the replay buffer on the device.

    update(state):
      collect   lax.scan over `steps_per_update` control steps: uniform random actions during
                warm-up, else the deterministic actor + Gaussian exploration noise
      store     the transitions go into one ring buffer [T, B, ...]; column b of every row is
                environment b, so morphology k owns columns k*E .. (k+1)*E - 1
      train     lax.scan over rounds of `policy_delay` critic steps followed by one actor step
                and a Polyak update of both targets; each step samples `batch_size` transitions
                of every morphology (one loss over all of them: unitary scalarisation)

The critics are twin per-node Q functions (amorph.models.make_q). For Amorpheus (and the other
kinds) every real node predicts the return and its TD error against the shared scalar reward is
a separate term of the loss; the actor maximises the mean per-node Q1. For SMP the critic's value
is the sum of its per-limb values (SPEC §4). Targets use target policy smoothing and the minimum
of the twins (per node where the values are per node); they bootstrap through truncation and not
through termination.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import Any

import jax
import jax.numpy as jnp
import optax
from flax import struct

from amorph.algos.common import action_mask, device_keys, episode_metrics, kept_graph, lane_graph, pmean
from amorph.models import Policy, frozen_optimizer, make_q
from amorph.models.common import masked_mean
from envs.batch import GraphObs


@dataclasses.dataclass(frozen=True)
class TD3Config:
    num_envs: int = 1  # environments per morphology
    batch_size: int = 100  # transitions sampled per morphology per gradient step
    gamma: float = 0.99  # discount
    tau: float = 0.046  # Polyak rate of the target networks
    policy_noise: float = 0.2  # target policy smoothing: std of the noise on the target action ...
    noise_clip: float = 0.5  # ... clipped to +-noise_clip
    exploration_noise: float = 0.126  # std of the Gaussian noise on the acting policy
    policy_delay: int = 2  # critic steps per actor and target update
    warmup: int = 10_000  # uniformly random control steps per morphology before learning
    replay_size: int = 1_000_000  # transitions kept per morphology
    lr: float = 1e-4  # Adam learning rate, actor and critic
    max_grad_norm: float = 0.1  # global-norm gradient clip, actor and critic (Amorpheus's)
    updates_per_step: float = 1.0  # gradient steps per environment step (over all morphologies)
    steps_per_update: int = 50  # control steps collected per jitted update
    unroll: int = 1  # rounds per iteration of the gradient loop (same numbers; fewer, longer GPU loop steps)
    # (a resume from a portable export, on another machine, empties the buffer; a run from its start is not affected)
    refill_updates: int = 0  # after a resume that emptied the buffer: updates that collect, with no gradient step

    def __post_init__(self):
        for name in ("num_envs", "batch_size", "policy_delay", "replay_size", "steps_per_update", "unroll"):
            if getattr(self, name) < 1:
                raise ValueError(f"td3.{name} must be >= 1, got {getattr(self, name)}")
        if not 0 < self.gamma <= 1:
            raise ValueError(f"td3.gamma must be in (0, 1], got {self.gamma}")
        if not 0 < self.tau <= 1:
            raise ValueError(f"td3.tau must be in (0, 1], got {self.tau}")
        for name in ("policy_noise", "noise_clip", "exploration_noise", "warmup", "refill_updates"):
            if getattr(self, name) < 0:
                raise ValueError(f"td3.{name} must be >= 0, got {getattr(self, name)}")
        if self.lr <= 0 or self.max_grad_norm <= 0 or self.updates_per_step <= 0:
            raise ValueError("td3.lr, td3.max_grad_norm and td3.updates_per_step must be > 0")


@struct.dataclass
class Replay:
    obs: jax.Array  # [T, B, N, F]
    next_obs: jax.Array  # [T, B, N, F] the observation after the step (before any auto-reset)
    action: jax.Array  # [T, B, N]
    reward: jax.Array  # [T, B]
    terminal: jax.Array  # [T, B] 1 where the episode terminated (not where it was truncated)
    pos: jax.Array  # [] next row to write
    size: jax.Array  # [] rows filled

    @classmethod
    def empty(cls, t: int, b: int, n: int, f: int) -> Replay:
        """A buffer of t rows of B environments, N nodes and F features per node."""
        return cls(
            obs=jnp.zeros((t, b, n, f)),
            next_obs=jnp.zeros((t, b, n, f)),
            action=jnp.zeros((t, b, n)),
            reward=jnp.zeros((t, b)),
            terminal=jnp.zeros((t, b)),
            pos=jnp.zeros((), jnp.int32),
            size=jnp.zeros((), jnp.int32),
        )

    def add(self, rows: dict) -> Replay:
        """Write [t, B, ...] rows at pos; the capacity is a multiple of t, so a block never wraps."""
        fields = {k: jax.lax.dynamic_update_slice_in_dim(getattr(self, k), x, self.pos, 0) for k, x in rows.items()}
        t, capacity = rows["reward"].shape[0], self.reward.shape[0]
        return self.replace(**fields, pos=(self.pos + t) % capacity, size=jnp.minimum(self.size + t, capacity))


@struct.dataclass
class TD3State:
    params: Any  # {"policy": ..., "q": ...}
    target: Any  # target copies of params
    opt_state: Any  # {"policy": ..., "q": ...}
    replay: Replay
    env_state: Any
    key: jax.Array
    update: jax.Array  # [] int32 updates done
    env_steps: jax.Array  # [] int32 environment steps done (all devices)
    grad_steps: jax.Array  # [] int32 critic steps done


def td3_targets(reward, terminal, q_next, gamma):
    """[B, M] targets r + gamma (1 - terminal) min(Q1', Q2') from the twins' q_next [2, B, M]
    (M values per transition: one per node, or one)."""
    return reward[:, None] + gamma * (1.0 - terminal)[:, None] * jnp.min(q_next, axis=0)


def critic_loss(q, targets, mask):
    """Sum over the twins of the mean squared TD error over real values: q [2, B, M], mask [B, M]."""
    return jax.vmap(lambda qi: masked_mean(jnp.square(qi - targets), mask).mean())(q).sum()


def saturated_fraction(action: jax.Array, mask: jax.Array, bound: float = 0.99) -> jax.Array:
    """The fraction of the real actions (`mask`) whose magnitude is beyond `bound`."""
    return masked_mean((jnp.abs(action) > bound).astype(jnp.float32), mask, axis=None)


def _raw_features(obs: GraphObs) -> GraphObs:
    return obs


class TD3:
    """Binds an environment batch, a policy and a config into init / update functions (see module
    docstring; data parallelism as in amorph.algos.common)."""

    # logged per update; saturated_actions: the fraction of the actor step's actions beyond 0.99 in
    # magnitude, where a tanh actor passes its critic's gradient on at a slope below 0.02 (one whose
    # every action sits there stops learning: see bench/actor_saturation.py)
    LOSSES = ("critic_loss", "actor_loss", "q", "saturated_actions")
    SHOWN = ("critic_loss", "q", "saturated_actions")  # on the progress line

    def __init__(
        self,
        env,
        policy: Policy,
        config: TD3Config,
        total_steps: int,
        frozen: tuple[str, ...] = (),
        axis_name: str | None = None,
        num_devices: int = 1,
        frozen_sweep: tuple[tuple[str, ...], ...] = (),
        graph_lanes: bool = False,
    ):
        if not policy.config.squashed:
            raise ValueError("TD3 needs a bounded actor: set policy.squash true")
        self.env, self.policy, self.config = env, policy, config
        self.q_module, _ = make_q(policy.config, policy.spec)
        self.per_node = policy.config.kind != "smp"
        self.frozen, self.frozen_sweep, self.axis_name = frozen, frozen_sweep, axis_name  # sweep: see PPO
        self.graph_lanes = graph_lanes  # a topology sweep: `init`'s variant picks the graph (see PPO)
        self.num_morphs = len(env.morphologies)
        self.local_steps = env.batch_size * config.steps_per_update
        self.steps_per_update = self.local_steps * num_devices
        self.num_updates = max(1, total_steps // self.steps_per_update)
        rounds = round(config.updates_per_step * self.steps_per_update / config.policy_delay)
        self.rounds = max(1, rounds)  # each round: policy_delay critic steps, one actor step
        rows = -(-config.replay_size // env.num_envs)
        self.capacity = -(-rows // config.steps_per_update) * config.steps_per_update
        self.warmup_updates = -(-config.warmup // (env.num_envs * num_devices * config.steps_per_update))
        self.mask = jnp.asarray(env.node_mask)

    # ------------------------------------------------------------------------------ helpers
    def replay_bytes(self) -> int:
        """Bytes of one seed's replay buffer on one device (from its shapes; nothing allocated)."""
        shape = (self.capacity, self.env.batch_size, self.env.max_nodes, self.env.feature_size)
        empty = jax.eval_shape(lambda: Replay.empty(*shape))
        return sum(x.size * x.dtype.itemsize for x in jax.tree.leaves(empty))

    def policy_input(self, state: TD3State, policy=None):
        """obs -> what the trained policy acts on: TD3 acts on raw features, as SMP and Amorpheus
        (`policy`, the one that acts, as PPO's, changes nothing here)."""
        return jax.tree_util.Partial(_raw_features)

    def actor(self, params, obs: GraphObs) -> jax.Array:
        mean, _, _ = self.policy.apply(params, obs)
        return mean * action_mask(self.policy.spec, obs)

    def q(self, params, obs: GraphObs, action) -> tuple[jax.Array, jax.Array]:
        """Both twins' values [2, B, M] and which are real [B, M]: per node (M = N), or the
        critic's one value per transition (M = 1, SMP)."""
        q, q_nodes = self.q_module.apply(params, obs.nodes, obs.mask, self.policy.graph(obs.morph_id), action)
        if self.per_node:
            return q_nodes, obs.mask
        return q[..., None], jnp.ones(q.shape[1:] + (1,), bool)

    def _optimizers(self, params, variant: int | jax.Array = 0):
        c = self.config
        base = optax.chain(optax.clip_by_global_norm(c.max_grad_norm), optax.adam(c.lr))
        policy = frozen_optimizer(base, params["policy"], self.frozen, self.frozen_sweep, variant)
        return {"policy": policy, "q": base}

    def init(
        self, key: jax.Array, device: int | jax.Array = 0, variant: int | jax.Array = 0, env_state=None
    ) -> TD3State:
        k_pi, k_q = jax.random.split(key)
        k_env, k_run = device_keys(key, device)
        if env_state is None:  # else the reset of k_env, made by the caller (Lifted.init)
            env_state = jax.jit(self.env.reset)(k_env)  # jitted even when init runs eagerly (see Lifted.init)
        if self.graph_lanes:
            env_state = lane_graph(env_state, variant, self.num_morphs)
        obs = env_state.obs
        params = {
            "policy": self.policy.init(k_pi, obs),
            "q": self.q_module.init(k_q, obs.nodes, obs.mask, self.policy.graph(obs.morph_id), obs.mask * 0.0),
        }
        opts = self._optimizers(params, variant)
        opt_state = {name: opts[name].init(params[name]) for name in opts}
        replay = Replay.empty(self.capacity, *obs.nodes.shape)
        zero = jnp.zeros((), jnp.int32)
        return TD3State(params, params, opt_state, replay, env_state, k_run, zero, zero, zero)

    # ------------------------------------------------------------------------------- update
    def _collect(self, state: TD3State, counter, key):
        c = self.config
        random_phase = counter < self.warmup_updates

        def one_step(env_state, key):
            k_noise, k_rand = jax.random.split(key)
            obs = env_state.obs
            amask = action_mask(self.policy.spec, obs)
            acting = self.actor(state.params["policy"], obs)
            acting = jnp.clip(acting + c.exploration_noise * jax.random.normal(k_noise, acting.shape), -1.0, 1.0)
            uniform = jax.random.uniform(k_rand, acting.shape, minval=-1.0, maxval=1.0)
            action = jnp.where(random_phase, uniform, acting) * amask
            nxt = self.env.step(env_state, action)
            if self.graph_lanes:
                nxt = kept_graph(env_state, nxt)
            row = {
                "obs": obs.nodes,
                "next_obs": nxt.info["last_obs"],
                "action": action,
                "reward": nxt.reward,
                "terminal": nxt.done * (1.0 - nxt.info["truncation"]),
            }
            return nxt, (row, nxt.done, nxt.info["final_return"], nxt.info["final_length"].astype(jnp.float32))

        return jax.lax.scan(one_step, state.env_state, jax.random.split(key, c.steps_per_update))

    def _sample(self, replay: Replay, key, graph_ids: jax.Array | None = None) -> dict:
        """batch_size transitions of every morphology: [K * batch_size, ...]. `graph_ids` [B]: each
        environment's morph id as its observations carry it (offset in a topology sweep's lane)."""
        e, bs = self.env.num_envs, self.config.batch_size
        k_t, k_e = jax.random.split(key)
        t = jax.random.randint(k_t, (self.num_morphs, bs), 0, replay.size)
        col = jnp.arange(self.num_morphs)[:, None] * e + jax.random.randint(k_e, (self.num_morphs, bs), 0, e)
        t, col = t.reshape(-1), col.reshape(-1)
        morph_id = col // e
        batch = {name: getattr(replay, name)[t, col] for name in ("obs", "next_obs", "action", "reward", "terminal")}
        batch["morph_id"] = morph_id if graph_ids is None else graph_ids[col]
        batch["mask"] = self.mask[morph_id]
        return batch

    def _critic_step(self, replay: Replay, graph_ids, opts: dict, carry, key):
        params, target, opt_state = carry
        c = self.config
        k_sample, k_noise = jax.random.split(key)
        b = self._sample(replay, k_sample, graph_ids)
        obs = GraphObs(b["obs"], b["mask"], b["morph_id"])
        next_obs = GraphObs(b["next_obs"], b["mask"], b["morph_id"])
        amask = action_mask(self.policy.spec, next_obs)
        noise = jnp.clip(c.policy_noise * jax.random.normal(k_noise, b["action"].shape), -c.noise_clip, c.noise_clip)
        next_action = jnp.clip(self.actor(target["policy"], next_obs) + noise, -1.0, 1.0) * amask
        q_next, _ = self.q(target["q"], next_obs, next_action)
        y = jax.lax.stop_gradient(td3_targets(b["reward"], b["terminal"], q_next, c.gamma))

        def loss_fn(q_params):
            q, real = self.q(q_params, obs, b["action"])
            return critic_loss(q, y, real), (q, real)

        (loss, (q, real)), grads = jax.value_and_grad(loss_fn, has_aux=True)(params["q"])
        grads = pmean(grads, self.axis_name)
        updates, q_opt = opts["q"].update(grads, opt_state["q"], params["q"])
        params = {**params, "q": optax.apply_updates(params["q"], updates)}
        metrics = {"critic_loss": loss, "q": masked_mean(q[0], real).mean()}
        return (params, target, {**opt_state, "q": q_opt}), (metrics, obs)

    def _round(self, replay: Replay, graph_ids, opts: dict, carry, key):
        """policy_delay critic steps, then one actor step on the last batch and a target update."""
        keys = jax.random.split(key, self.config.policy_delay)
        step = functools.partial(self._critic_step, replay, graph_ids, opts)
        carry, (metrics, obs) = jax.lax.scan(step, carry, keys, unroll=self.config.unroll > 1)
        params, target, opt_state = carry
        obs = jax.tree.map(lambda x: x[-1], obs)

        def actor_loss(pi_params):
            action = self.actor(pi_params, obs)
            q, real = self.q(params["q"], obs, action)
            return -masked_mean(q[0], real).mean(), action

        (loss, action), grads = jax.value_and_grad(actor_loss, has_aux=True)(params["policy"])
        grads = pmean(grads, self.axis_name)
        updates, pi_opt = opts["policy"].update(grads, opt_state["policy"], params["policy"])
        params = {**params, "policy": optax.apply_updates(params["policy"], updates)}
        tau = self.config.tau
        target = jax.tree.map(lambda t, p: (1 - tau) * t + tau * p, target, params)
        metrics = jax.tree.map(jnp.mean, metrics)
        metrics["actor_loss"] = loss
        metrics["saturated_actions"] = saturated_fraction(action, action_mask(self.policy.spec, obs))
        return (params, target, {**opt_state, "policy": pi_opt}), metrics

    def train(self, replay: Replay, carry, key, graph_ids: jax.Array | None = None):
        """`rounds` rounds of gradient steps on `replay`: (params, target, opt_state) -> same, metrics.
        `graph_ids`: the environments' morph ids where a topology sweep offsets them (see `_sample`)."""
        one_round = functools.partial(self._round, replay, graph_ids, self._optimizers(carry[0]))
        keys = jax.random.split(key, self.rounds)
        carry, metrics = jax.lax.scan(one_round, carry, keys, unroll=min(self.config.unroll, self.rounds))
        return carry, jax.tree.map(jnp.mean, metrics)

    # The seeds of a run take their updates together and fill their buffers alike, so `Lifted`
    # passes the update counter and the buffer's fill once, unbatched, beside the seeds' states
    # (`shared`): the cond on them then stays a branch under the vmap over seeds. On the seeds' own
    # (batched) values it would become a select that runs the gradient steps during warm-up too.
    def shared(self, state: TD3State) -> tuple[jax.Array, jax.Array]:
        """The update counter and the replay buffer's filled rows of a state stacked over seeds (the
        same in every seed): `update`'s `shared`."""
        return state.update[0], state.replay.size[0]

    def learning(self, counter, filled) -> jax.Array:
        """Whether the update at `counter`, on a buffer of `filled` rows before it adds its own, takes
        gradient steps: past the warm-up, and, where the buffer holds fewer rows than the updates
        so far wrote (it was emptied by a resume), once it has `refill_updates` updates' rows."""
        t = self.config.steps_per_update
        written = jnp.minimum(t * (counter + 1), self.capacity)  # what an uninterrupted run holds
        needed = jnp.minimum((self.config.refill_updates + 1) * t, written)
        return (counter + 1 >= self.warmup_updates) & (jnp.minimum(filled + t, self.capacity) >= needed)

    def update(self, state: TD3State, shared: tuple | None = None) -> tuple[TD3State, dict]:
        """One collect-store-train cycle; no gradient steps during warm-up or a refill. `shared`:
        the update counter and the buffer's filled rows where several seeds' states share them
        (default: this state's, `state.update` and `state.replay.size`)."""
        counter, filled = (state.update, state.replay.size) if shared is None else shared
        key, k_collect, k_train = jax.random.split(state.key, 3)
        env_state, (rows, done, final_return, final_length) = self._collect(state, counter, k_collect)
        replay = state.replay.add(rows)

        def train(carry):
            return self.train(replay, carry, k_train, env_state.obs.morph_id if self.graph_lanes else None)

        def skip(carry):  # no gradient step, so no loss to log: nan (the CSV's "nan", no TensorBoard point)
            return carry, {name: jnp.full((), jnp.nan) for name in self.LOSSES}

        learning = self.learning(counter, filled)
        carry = (state.params, state.target, state.opt_state)
        (params, target, opt_state), metrics = jax.lax.cond(learning, train, skip, carry)
        metrics = pmean(metrics, self.axis_name)
        metrics.update(episode_metrics(self.env, done, final_return, final_length, rows["reward"], self.axis_name))
        grad_steps = state.grad_steps + jnp.where(learning, self.rounds * self.config.policy_delay, 0)
        new_state = TD3State(
            params,
            target,
            opt_state,
            replay,
            env_state,
            key,
            state.update + 1,
            state.env_steps + self.steps_per_update,
            grad_steps.astype(jnp.int32),
        )
        return new_state, metrics
