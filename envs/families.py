"""Per-family rules: frame skip, reward terms, termination, reset noise, node types.

Each family is one `Family` in the FAMILIES registry; a generated XML names its family in
`<custom><text name="amorph_family">`, and any other XML runs as `generic`:

  generic     reward  forward velocity of the root body along +x (per control step) + alive
                      bonus 1 - 1e-3 * sum(a^2); frame skip 4;
              ends    only when the state is not finite, or, where the XML declares
                      `<numeric name="amorph_healthy_z" data="lo [hi]">`, when the root body's
                      height leaves (lo, hi).

Rewards are a dict of named terms (their sum is the reward), computed per environment from the
data before and after one control step; `a` is the action clipped to [-1, 1].
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import jax
import jax.numpy as jnp
from mujoco import mjx

Terms = dict[str, jax.Array]


@dataclasses.dataclass(frozen=True)
class StepInfo:
    """What a family's reward and termination may look at, for one environment."""

    before: mjx.Data  # fresh kinematics at the start of the control step
    after: mjx.Data  # fresh kinematics (and cfrc_ext where the family needs it) at its end
    action: jax.Array  # [nu] in [-1, 1]
    dt: float  # control step in seconds
    consts: dict  # per-morphology constants from Family.constants


@dataclasses.dataclass(frozen=True)
class Family:
    name: str
    frame_skip: int
    features: str  # default node-feature scheme (envs.features.SCHEMES)
    reward: Callable[[StepInfo], Terms]
    terminated: Callable[[StepInfo], jax.Array]
    qpos_noise: tuple[str, float]  # ("uniform", half-width) or ("normal", std)
    qvel_noise: tuple[str, float]
    terms: tuple[str, ...]  # names of the reward terms, as `reward` returns them
    needs_cfrc: bool = False  # reward or termination reads cfrc_ext
    resample_reset: bool = False  # redraw the reset noise until the state is not terminal


def _finite(d: mjx.Data) -> jax.Array:
    return jnp.isfinite(d.qpos).all() & jnp.isfinite(d.qvel).all()


def _ctrl_cost(info: StepInfo, weight: float) -> jax.Array:
    return -weight * jnp.sum(jnp.square(info.action))


# --------------------------------------------------------------------------- SMP families
def _planar_reward(ctrl_weight: float, alive: float) -> Callable[[StepInfo], Terms]:
    def reward(info: StepInfo) -> Terms:
        terms = {
            "forward": (info.after.qpos[0] - info.before.qpos[0]) / info.dt,
            "ctrl": _ctrl_cost(info, ctrl_weight),
        }
        if alive:
            terms["alive"] = jnp.asarray(alive, jnp.float32)
        return terms

    return reward


def _planar_terminated(max_abs_state: float | None) -> Callable[[StepInfo], jax.Array]:
    """Root height qpos[1] outside the declared bounds, |torso angle| >= 1, non-finite state."""

    def terminated(info: StepInfo) -> jax.Array:
        d = info.after
        lo, hi = info.consts["healthy_z"]
        healthy = (d.qpos[1] > lo) & (d.qpos[1] < hi) & (jnp.abs(d.qpos[2]) < 1.0) & _finite(d)
        if max_abs_state is not None:
            state = jnp.concatenate([d.qpos, d.qvel])[2:]
            healthy &= (jnp.abs(state) < max_abs_state).all()
        return ~healthy

    return terminated


def _never(info: StepInfo) -> jax.Array:
    return ~_finite(info.after)


def cfrc_ext(d: mjx.Data) -> jax.Array:
    """[nbody, 6] external contact forces (after `mjx.rne_postconstraint`). mujoco-mjx 3.17
    deprecates reading them from `Data` itself and keeps them in its JAX implementation's part."""
    return getattr(d, "_impl", d).cfrc_ext


# ------------------------------------------------------------------------------ centipede
def _centipede_reward(info: StepInfo) -> Terms:
    c = info.consts
    last = c["torsos"][-1]
    n = c["num_legs"]
    cfrc = jnp.clip(cfrc_ext(info.after), -1.0, 1.0)
    return {
        "forward": (info.after.xipos[last, 0] - info.before.xipos[last, 0]) / info.dt,
        "ctrl": _ctrl_cost(info, 2.0 / n),
        "contact": -(2e-3 / n) * jnp.sum(jnp.square(cfrc)),
        "alive": jnp.asarray(1.0, jnp.float32),
    }


def centipede_unhealthy(d: mjx.Data, torsos: jax.Array) -> jax.Array:
    z = d.xpos[torsos, 2]
    y = d.xpos[torsos, 1]
    bad_height = ((z <= 0.35) | (z >= 1.15)).any()
    bad_twist = (jnp.abs(jnp.diff(y)) >= 0.45).any()
    return bad_height | bad_twist | ~_finite(d)


def _centipede_terminated(info: StepInfo) -> jax.Array:
    return centipede_unhealthy(info.after, info.consts["torsos"])


# -------------------------------------------------------------------------------- generic
def _generic_reward(info: StepInfo) -> Terms:
    root = info.consts["root_body"]
    return {
        "forward": (info.after.xpos[root, 0] - info.before.xpos[root, 0]) / info.dt,
        "ctrl": _ctrl_cost(info, 1e-3),
        "alive": jnp.asarray(1.0, jnp.float32),
    }


def _generic_terminated(info: StepInfo) -> jax.Array:
    d = info.after
    done = ~_finite(d)
    if info.consts["healthy_z"] is not None:
        lo, hi = info.consts["healthy_z"]
        z = d.xpos[info.consts["root_body"], 2]
        done |= (z <= lo) | (z >= hi)
    return done


_SMP_NOISE = (("uniform", 0.005), ("uniform", 0.005))
_WALK_TERMS = ("forward", "ctrl", "alive")

FAMILIES: dict[str, Family] = {
    "walker": Family("walker", 4, "smp", _planar_reward(1e-3, 1.0), _planar_terminated(None), *_SMP_NOISE, _WALK_TERMS),
    "hopper": Family(
        "hopper", 4, "smp", _planar_reward(1e-3, 1.0), _planar_terminated(100.0), *_SMP_NOISE, _WALK_TERMS
    ),
    "humanoid": Family(
        "humanoid", 4, "smp", _planar_reward(1e-3, 1.0), _planar_terminated(None), *_SMP_NOISE, _WALK_TERMS
    ),
    "cheetah": Family(
        "cheetah",
        4,
        "smp",
        _planar_reward(0.1, 0.0),
        _never,
        ("uniform", 0.1),
        ("normal", 0.1),
        ("forward", "ctrl"),
    ),
    "centipede": Family(
        "centipede",
        5,
        "nervenet",
        _centipede_reward,
        _centipede_terminated,
        ("uniform", 0.1),
        ("normal", 0.1),
        ("forward", "ctrl", "contact", "alive"),
        needs_cfrc=True,
        resample_reset=True,
    ),
    "generic": Family("generic", 4, "general", _generic_reward, _generic_terminated, *_SMP_NOISE, _WALK_TERMS),
}


# Limb-type rules: (substring of the body or joint name, node type), first match wins.
_TYPE_RULES = {
    "walker": (("1", "thigh"), ("2", "shin"), ("3", "foot")),
    "hopper": (("thigh", "thigh"), ("leg", "shin"), ("foot", "foot")),
    "cheetah": (("thigh", "thigh"), ("shin", "shin"), ("foot", "foot")),
    "humanoid": (("thigh", "thigh"), ("shin", "shin"), ("upper_arm", "shoulder"), ("lower_arm", "elbow")),
    "centipede": (("hip", "hip"), ("ankle", "ankle"), ("bodyupdown", "bodyupdown"), ("body", "body")),
}

# The four limb types of SMP's one-hot, per family (humanoid: the types it was meant to have).
SMP_ONE_HOT = {
    "walker": ("root", "thigh", "shin", "foot"),
    "hopper": ("root", "thigh", "shin", "foot"),
    "cheetah": ("root", "thigh", "shin", "foot"),
    "humanoid": ("thigh", "shin", "shoulder", "elbow"),
}


def node_type(family: str, body: str, joint: str, is_root: bool) -> str:
    if is_root:
        return "root"
    for needle, kind in _TYPE_RULES.get(family, ()):
        if needle in (joint if family == "centipede" else body):
            return kind
    return "joint"
