"""Shared set-up: CPU flags, a persistent compilation cache, and environments built once."""

import os
import pathlib
import tempfile

# MJX on deep kinematic trees is tens of times slower on the CPU without this flag.
os.environ.setdefault("XLA_FLAGS", "--xla_cpu_use_fusion_emitters=false")
# The tests compile far more than they run: with XLA's back end at optimisation level 0 a cold
# `.ci/run` on 2 cores took 12 min 45 s instead of 26 min (bench/RESULTS.md). The programs compute
# the same numbers up to rounding; child processes inherit the flags, so they compile alike.
if "--xla_backend_optimization_level" not in os.environ["XLA_FLAGS"]:
    os.environ["XLA_FLAGS"] += " --xla_backend_optimization_level=0"
os.environ.setdefault("JAX_PLATFORMS", "cpu")
os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering (eval.py --video)

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import pytest  # noqa: E402

_CACHE = pathlib.Path(tempfile.gettempdir()) / "amorph-test-jax-cache"
jax.config.update("jax_compilation_cache_dir", str(_CACHE))
jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.5)

import envs  # noqa: E402

_ENVS: dict = {}
_JITS: dict = {}


def cached_env(names, num_envs=2, **kwargs) -> envs.MultiMorphEnv:
    """One environment (and its jitted reset/step) per argument set for the whole session."""
    key = (tuple(names), num_envs, tuple(sorted(kwargs.items())))
    if key not in _ENVS:
        env = envs.make(list(names), num_envs=num_envs, **kwargs)
        _ENVS[key] = env
        _JITS[key] = (jax.jit(env.reset), jax.jit(env.step))
    return _ENVS[key]


def jitted(env) -> tuple:
    for key, value in _ENVS.items():
        if value is env:
            return _JITS[key]
    raise KeyError("environment not made by cached_env")


@pytest.fixture(scope="session")
def walker_env():
    return cached_env(["walker_7_main"], num_envs=2)


def tiny_config():
    """A PPO run small enough for a test: one cheetah, MLP policy, 2 updates of 32 steps."""
    from amorph.algos.ppo import PPOConfig  # noqa: PLC0415
    from amorph.config import Config  # noqa: PLC0415
    from amorph.models import PolicyConfig  # noqa: PLC0415

    return Config(
        morphologies=("cheetah_2_back",),
        total_steps=64,
        checkpoint_every=1,
        policy=PolicyConfig(kind="mlp"),
        ppo=PPOConfig(num_envs=2, rollout=16, epochs=2, minibatches=2),
    )


def constant_output(params, c: float):
    """`params` with every kernel 0 and every bias `c`: a network that outputs c wherever its last
    layer is a biased dense one, whatever its input."""
    return jax.tree_util.tree_map_with_path(
        lambda path, x: jnp.full_like(x, c) if "bias" in jax.tree_util.keystr(path) else jnp.zeros_like(x),
        params,
    )
