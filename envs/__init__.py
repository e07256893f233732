"""MJX environments whose observation is a padded node graph.

env = envs.make(["walker_7_main", "hopper_3", "path/to/robot.xml"], num_envs=8)
state = env.reset(jax.random.PRNGKey(0))
state = jax.jit(env.step)(state, actions)   # actions [K*E, N] in [-1, 1]
"""

from __future__ import annotations

import morphologies
from envs.batch import PHYSICS, GraphObs, MultiMorphEnv, Physics
from envs.families import FAMILIES
from envs.features import SCHEMES
from envs.morphology import Morphology, MorphologyError, load

__all__ = [
    "FAMILIES",
    "PHYSICS",
    "SCHEMES",
    "GraphObs",
    "Morphology",
    "MorphologyError",
    "MultiMorphEnv",
    "Physics",
    "load",
    "make",
]


def make(
    names_or_paths,
    num_envs: int = 1,
    *,
    split: str = "train",
    features: str = "auto",
    smp_compat: bool = False,
    episode_length: int = 1000,
    physics: str | Physics = "original",
    max_nodes: int | None = None,
    frame_skip: int | None = None,
    reset_pool: int | None = None,
) -> MultiMorphEnv:
    """One batch over the named morphologies (registered names, benchmark names, XML paths).

    features: "auto" (each family's default scheme if the batch agrees, else "general"), or one
    of envs.SCHEMES. physics: a name in envs.PHYSICS or a Physics. max_nodes pads beyond the
    largest robot. frame_skip overrides every family's own. reset_pool: start states drawn per
    morphology at reset, from which auto-reset picks (default max(num_envs, 64)); 0 draws a fresh
    start state inside every step (a larger, slower step; see envs/batch.py).
    """
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")
    if episode_length < 1:
        raise ValueError(f"episode_length must be >= 1, got {episode_length}")
    items = morphologies.resolve(names_or_paths, split)
    if not items:
        raise ValueError(f"no morphologies in {names_or_paths!r} (split {split!r})")
    morphs = [load(item) for item in items]
    if features == "auto":
        defaults = {FAMILIES[m.family].features for m in morphs}
        features = defaults.pop() if len(defaults) == 1 else "general"
    if features not in SCHEMES:
        raise ValueError(f"unknown features {features!r}; choose auto or one of {', '.join(SCHEMES)}")
    if isinstance(physics, str):
        if physics not in PHYSICS:
            raise ValueError(f"unknown physics {physics!r}; choose one of {', '.join(PHYSICS)}")
        physics = PHYSICS[physics]
    return MultiMorphEnv(
        morphs,
        num_envs,
        features,
        smp_compat=smp_compat,
        episode_length=episode_length,
        physics=physics,
        max_nodes=max_nodes,
        frame_skip=frame_skip,
        reset_pool=reset_pool,
    )
