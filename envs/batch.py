"""K morphologies x E environments as one batch with a padded node-graph observation.

Loop nesting of `MultiMorphEnv.step` (one jitted function):
  for each morphology k (a Python loop; one mjx.Model each, so shapes stay static)
    vmap over its E environments:
      frame_skip physics steps (envs/integrate.py) -> fresh kinematics -> reward terms,
      termination, node features
      where the episode ended (auto-reset): a start state, either one of the morphology's pool of
      start states drawn at `reset` (the default), or a fresh draw (reset_pool=0)
  concatenate the K blocks -> nodes [K*E, N, F], reward [K*E], ...
Rows k*E .. (k+1)*E - 1 of every array belong to morphology k.

Why a pool: a fresh draw puts the redraw loop (kinematics until SPEC's start checks pass) and a
second refresh (forward with the constraint solver) into every step, which doubles the compiled
step and, for centipede_20 (a third of the draws pass), runs some 20 rounds of kinematics per step.
The pool holds `reset_pool` draws of the same distribution per morphology (with replacement).
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np
from brax.envs.base import Env, State
from flax import struct
from mujoco import mjx

from amorph import graph
from envs import features, integrate
from envs.families import FAMILIES, Family, StepInfo
from envs.morphology import Morphology

_MAX_RESET_TRIES = 64
DEFAULT_POOL = 64  # the smallest default start pool per morphology


@struct.dataclass
class GraphObs:
    nodes: jax.Array  # [B, N, F] float32, zero on padded nodes
    mask: jax.Array  # [B, N] bool, True on real nodes
    morph_id: jax.Array  # [B] int32 index into the batch's morphologies


@dataclasses.dataclass(frozen=True)
class Physics:
    """Solver settings applied to every model of a batch; None keeps the XML's own value."""

    iterations: int | None = None  # constraint solver iterations
    ls_iterations: int | None = None  # line-search iterations
    disable_eulerdamp: bool = False  # skip implicit damping in the Euler integrator
    # Dense mass matrix and constraint Jacobian. The same equations as sparse; MJX's default
    # (sparse from nv >= 60, e.g. centipede_20) builds a larger graph that compiles slower.
    dense: bool = True

    def apply(self, mj_model):
        import mujoco  # noqa: PLC0415

        m = mj_model.__copy__()
        if self.iterations is not None:
            m.opt.iterations = self.iterations
        if self.ls_iterations is not None:
            m.opt.ls_iterations = self.ls_iterations
        if self.dense:
            m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
        if self.disable_eulerdamp:
            m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_EULERDAMP
        return m


# "fast" caps the solver (C MuJoCo converges within it on almost every step of these models).
# It keeps Euler's implicit damping: disabling it moves the cheetah (the one Euler family, with
# damped joints) by a median 0.045 rad per control step, and on the RK4 families it does nothing.
PHYSICS = {
    "original": Physics(),
    "fast": Physics(iterations=4, ls_iterations=8),
}


class _Robot:
    """One morphology compiled for MJX: its per-environment reset and control step."""

    def __init__(self, morph: Morphology, scheme: str, smp_compat: bool, physics: Physics, frame_skip):
        self.morph = morph
        self.family: Family = FAMILIES[morph.family]
        self.scheme = scheme
        self.smp_compat = smp_compat
        mj_model = physics.apply(morph.mj_model)
        self.model = mjx.put_model(mj_model)
        self.data0 = mjx.make_data(mj_model)
        self.integrate = integrate.PositionIntegrator(mj_model) if integrate.uses_rk4_step(mj_model) else None
        self.qpos0 = np.asarray(mj_model.qpos0, np.float32)
        self.frame_skip = frame_skip or self.family.frame_skip
        self.dt = float(mj_model.opt.timestep * self.frame_skip)
        self.idx = features.NodeIndex.build(morph)
        self.root_of_body = np.asarray(mj_model.body_rootid)
        self.actuator_node = morph.actuator_node
        self.needs_cfrc = self.family.needs_cfrc or scheme == "nervenet"
        torsos = [i for i in range(mj_model.nbody) if mj_model.body(i).name.startswith("torso_")]
        self.consts = {
            "healthy_z": morph.healthy_z,
            "root_body": morph.root_body,
            "torsos": np.asarray(torsos, np.int32),
            "num_legs": _num_legs(mj_model),
        }

    def refresh(self, d: mjx.Data) -> mjx.Data:
        """Kinematics (and cfrc_ext where needed) of the current qpos, qvel."""
        if self.needs_cfrc:
            return mjx.rne_postconstraint(self.model, mjx.forward(self.model, d))
        d = mjx.kinematics(self.model, d)
        return mjx.com_vel(self.model, mjx.com_pos(self.model, d))

    def observe(self, d: mjx.Data) -> jax.Array:
        return features.compute(self.scheme, d, self.idx, self.root_of_body, self.smp_compat)

    def _noise(self, key, spec, shape):
        kind, scale = spec
        if kind == "uniform":
            return jax.random.uniform(key, shape, minval=-scale, maxval=scale)
        return scale * jax.random.normal(key, shape)

    def _draw(self, key) -> mjx.Data:
        """A start state: noisy qpos, qvel on fresh data, no kinematics yet."""
        kq, kv = jax.random.split(key)
        qpos = self.qpos0 + self._noise(kq, self.family.qpos_noise, self.qpos0.shape)
        qvel = self._noise(kv, self.family.qvel_noise, (self.model.nv,))
        return self.data0.replace(qpos=qpos, qvel=qvel)

    def start(self, key) -> mjx.Data:
        """A start state as `_draw`, redrawn while terminal where the family asks for it.

        The check reads positions only, so the loop runs kinematics, not the full forward: under
        vmap the loop runs until every environment has drawn a good state (centipede_20 passes
        its checks on about a third of the draws, so a batch of thousands takes some 20 rounds)."""
        if not self.family.resample_reset:
            return self._draw(jax.random.split(key)[1])

        def again(carry):
            _, key, tries, _ = carry
            key, sub = jax.random.split(key)
            d = self._draw(sub)
            return d, key, tries + 1, self.start_is_terminal(d)

        def bad(carry):
            _, _, tries, terminal = carry
            return terminal & (tries < _MAX_RESET_TRIES)

        return jax.lax.while_loop(bad, again, (self.data0, key, 0, jnp.bool_(True)))[0]

    def start_is_terminal(self, d: mjx.Data) -> jax.Array:
        """The family's termination check on a drawn start state (kinematics only)."""
        placed = mjx.kinematics(self.model, d)
        return self.family.terminated(StepInfo(placed, placed, jnp.zeros(self.model.nu), self.dt, self.consts))

    def reset(self, key) -> tuple[mjx.Data, jax.Array]:
        d = self.refresh(self.start(key))
        return d, self.observe(d)

    def advance(self, d: mjx.Data, action: jax.Array) -> mjx.Data:
        """frame_skip physics steps under `action` [nu] in [-1, 1]; kinematics not refreshed."""
        return integrate.physics_steps(self.model, d.replace(ctrl=action), self.frame_skip, self.integrate)

    def advance_refreshed(self, d: mjx.Data, action: jax.Array) -> mjx.Data:
        """`refresh(advance(d, action))`. After RK4 steps the refresh is the steps' own closing
        forward evaluation (one forward in the compiled graph, instead of a forward and a separate
        kinematics pass): the same kinematics, plus the accelerations at the new state."""
        if self.integrate is None:
            return self.refresh(self.advance(d, action))
        d = integrate.rk4_steps_forwarded(self.model, d.replace(ctrl=action), self.frame_skip, self.integrate)
        return mjx.rne_postconstraint(self.model, d) if self.needs_cfrc else d

    def _outcome(self, d: mjx.Data, after: mjx.Data, action: jax.Array):
        info = StepInfo(d, after, action, self.dt, self.consts)
        return after, self.observe(after), self.family.reward(info), self.family.terminated(info)

    def step(self, d: mjx.Data, action: jax.Array):
        """One control step of one environment: (data, nodes, reward terms, terminated)."""
        return self._outcome(d, self.advance_refreshed(d, action), action)

    def step_and_start(self, d: mjx.Data, action: jax.Array, key):
        """`step` plus a fresh start state for auto-reset: (step's outputs, start data, its nodes).
        The stepped state and the start state are refreshed as one vmapped pair, so the compiled
        graph holds one refresh."""
        pair = jax.tree.map(lambda a, b: jnp.stack([a, b]), self.advance(d, action), self.start(key))
        pair = jax.vmap(self.refresh)(pair)
        after, fresh = (jax.tree.map(lambda x, i=i: x[i], pair) for i in (0, 1))
        return self._outcome(d, after, action), fresh, self.observe(fresh)


def _num_legs(mj_model) -> int:
    return sum(mj_model.body(i).name.startswith("legbody_") for i in range(mj_model.nbody))


class MultiMorphEnv(Env):
    """One batch over `morphs` x `num_envs` environments (brax Env API).

    state.obs is a GraphObs; state.reward, state.done [B]; state.info["truncation"] [B] is 1 where
    the episode hit `episode_length` without terminating (bootstrap there);
    state.info["last_obs"] [B, N, F] holds the observation before an auto-reset;
    state.info["final_return"], ["final_length"] [B] the finished episode where done is 1;
    state.metrics holds every reward term by name [B] (zero where a family lacks the term).
    """

    def __init__(
        self,
        morphs: list[Morphology],
        num_envs: int,
        scheme: str,
        smp_compat: bool = False,
        episode_length: int = 1000,
        physics: Physics = PHYSICS["original"],
        max_nodes: int | None = None,
        frame_skip: int | None = None,
        reset_pool: int | None = None,
    ):
        if reset_pool is not None and reset_pool < 0:
            raise ValueError(f"reset_pool must be >= 0 (0: a fresh start state at every reset), got {reset_pool}")
        n_max = max(m.num_nodes for m in morphs)
        if max_nodes is not None and max_nodes < n_max:
            raise ValueError(f"max_nodes={max_nodes} is smaller than the largest robot ({n_max} nodes)")
        self.morphologies = list(morphs)
        self.num_envs = num_envs
        # Start states per morphology for auto-reset; 0 draws a fresh one inside every step.
        self.reset_pool = max(num_envs, DEFAULT_POOL) if reset_pool is None else reset_pool
        self.scheme = scheme
        self.episode_length = episode_length
        self.max_nodes = max_nodes or n_max
        self.feature_size = features.SCHEMES[scheme]
        self.robots = [_Robot(m, scheme, smp_compat, physics, frame_skip) for m in morphs]
        self.term_names = sorted({t for r in self.robots for t in r.family.terms})
        self.morph_id = np.repeat(np.arange(len(morphs), dtype=np.int32), num_envs)
        self.node_mask = graph.padded(morphs, "none", self.max_nodes)["mask"]  # [K, N]

    # ------------------------------------------------------------------ host-side graph facts
    @property
    def batch_size(self) -> int:
        return len(self.morphologies) * self.num_envs

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.morphologies]

    def graph(self, topology: str = "morphology") -> dict[str, np.ndarray]:
        """Per-morphology padded graph arrays under `topology` (amorph.graph.padded)."""
        return graph.padded(self.morphologies, topology, self.max_nodes)

    # ------------------------------------------------------------------------- brax Env API
    @property
    def observation_size(self) -> int:
        return self.max_nodes * self.feature_size

    @property
    def action_size(self) -> int:
        return self.max_nodes

    @property
    def backend(self) -> str:
        return "mjx"

    def _obs(self, blocks: list[jax.Array]) -> GraphObs:
        nodes = jnp.concatenate([jnp.pad(b, ((0, 0), (0, self.max_nodes - b.shape[1]), (0, 0))) for b in blocks])
        return GraphObs(
            nodes=nodes.astype(jnp.float32),
            mask=jnp.asarray(self.node_mask[self.morph_id]),
            morph_id=jnp.asarray(self.morph_id),
        )

    def reset(self, rng: jax.Array) -> State:
        """Fresh start states; with a pool, also the pool (its first E entries start the batch)."""
        k_envs, k_pool, k_info = jax.random.split(rng, 3)
        env_keys = jax.random.split(k_envs, self.batch_size)
        datas, blocks, pools = [], [], []
        for k, robot in enumerate(self.robots):
            if self.reset_pool:
                pool_keys = jax.random.split(jax.random.fold_in(k_pool, k), max(self.reset_pool, self.num_envs))
                pool = jax.vmap(robot.reset)(pool_keys)
                d, nodes = jax.tree.map(lambda x: x[: self.num_envs], pool)
                pools.append(jax.tree.map(lambda x: x[: self.reset_pool], pool))
            else:
                d, nodes = jax.vmap(robot.reset)(env_keys[k * self.num_envs : (k + 1) * self.num_envs])
            datas.append(d)
            blocks.append(nodes)
        obs = self._obs(blocks)
        zeros = jnp.zeros(self.batch_size, jnp.float32)
        info = {
            "rng": jax.random.split(k_info, self.batch_size),
            "steps": jnp.zeros(self.batch_size, jnp.int32),
            "truncation": zeros,
            "return": zeros,
            "final_return": zeros,
            "final_length": jnp.zeros(self.batch_size, jnp.int32),
            "last_obs": obs.nodes,
        }
        if self.reset_pool:
            info["start_pool"] = tuple(pools)  # per morphology: (data [P, ...], nodes [P, n, F])
        metrics = {name: zeros for name in self.term_names}
        return State(tuple(datas), obs, zeros, zeros, metrics, info)

    def _stepped_and_start(self, k: int, state: State, ctrl: jax.Array, keys: jax.Array):
        """Morphology k's stepped environments and the start states that replace ended ones."""
        robot = self.robots[k]
        if not self.reset_pool:
            return jax.vmap(robot.step_and_start)(state.pipeline_state[k], ctrl, keys)
        stepped = jax.vmap(robot.step)(state.pipeline_state[k], ctrl)
        pick = jax.vmap(lambda key: jax.random.randint(key, (), 0, self.reset_pool))(keys)
        d_start, nodes_start = jax.tree.map(lambda x: x[pick], state.info["start_pool"][k])
        return stepped, d_start, nodes_start

    def step(self, state: State, action: jax.Array) -> State:
        """action [B, N] in [-1, 1]; values on padded nodes (and on the root) are ignored."""
        action = jnp.clip(action.astype(jnp.float32), -1.0, 1.0)
        split = jax.vmap(jax.random.split)(state.info["rng"])
        next_rng, reset_keys = split[:, 0], split[:, 1]
        datas, blocks, last, rewards, terminated, ended = [], [], [], [], [], []
        metrics = {name: [] for name in self.term_names}
        steps = state.info["steps"] + 1
        for k, robot in enumerate(self.robots):
            rows = slice(k * self.num_envs, (k + 1) * self.num_envs)
            ctrl = action[rows][:, robot.actuator_node]
            (d, nodes, terms, term), d_reset, nodes_reset = self._stepped_and_start(k, state, ctrl, reset_keys[rows])
            done = term | (steps[rows] >= self.episode_length)
            datas.append(jax.tree.map(lambda a, b, done=done: _where_rows(done, a, b), d_reset, d))
            blocks.append(_where_rows(done, nodes_reset, nodes))
            last.append(nodes)
            rewards.append(sum(terms.values()))
            terminated.append(term)
            ended.append(done)
            for name in self.term_names:
                metrics[name].append(terms.get(name, jnp.zeros(self.num_envs)))
        reward = jnp.concatenate(rewards).astype(jnp.float32)
        done = jnp.concatenate(ended)
        truncated = done & ~jnp.concatenate(terminated)
        ret = state.info["return"] + reward
        info = {
            **state.info,
            "rng": next_rng,
            "steps": jnp.where(done, 0, steps),
            "truncation": truncated.astype(jnp.float32),
            "return": jnp.where(done, 0.0, ret),
            "final_return": ret,
            "final_length": steps,
            "last_obs": self._obs(last).nodes,
        }
        metrics = {name: jnp.concatenate(v).astype(jnp.float32) for name, v in metrics.items()}
        return State(tuple(datas), self._obs(blocks), reward, done.astype(jnp.float32), metrics, info)


def _where_rows(cond: jax.Array, a: jax.Array, b: jax.Array) -> jax.Array:
    return jnp.where(cond.reshape(cond.shape + (1,) * (a.ndim - 1)), a, b)
