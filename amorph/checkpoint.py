"""Checkpoints: a run folder holds config.json and orbax steps of the whole TrainState.

orbax writes each step to a temporary folder and renames it when complete, so a stopped process
never leaves a half-written checkpoint behind; the newest complete step is the one restored.
"""

from __future__ import annotations

import json
import os
import pathlib
import tempfile

import jax
import jax.numpy as jnp
import orbax.checkpoint as ocp

from amorph.config import Config


def write_config(run_dir: pathlib.Path, config: Config) -> None:
    run_dir.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=run_dir, suffix=".json.tmp")
    with os.fdopen(fd, "w") as f:
        f.write(config.to_json())
    os.replace(tmp, run_dir / "config.json")


def read_config(run_dir: pathlib.Path) -> Config:
    path = pathlib.Path(run_dir) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no config.json; not a run folder written by train.py")
    try:
        return Config.from_json(path.read_text())
    except (json.JSONDecodeError, TypeError) as err:
        raise ValueError(f"{path}: corrupt or incompatible config ({err})") from None


def manager(run_dir: pathlib.Path) -> ocp.CheckpointManager:
    options = ocp.CheckpointManagerOptions(max_to_keep=3, create=True)
    return ocp.CheckpointManager(pathlib.Path(run_dir).absolute() / "checkpoints", options=options)


def _fill_empty(tree):
    """orbax refuses zero-size arrays (MJX data has some): store one element in their place."""
    return jax.tree.map(lambda x: jnp.zeros((1,), x.dtype) if x.size == 0 else x, tree)


def save(mngr: ocp.CheckpointManager, step: int, state) -> None:
    mngr.save(step, args=ocp.args.StandardSave(_fill_empty(state)))
    mngr.wait_until_finished()


def restore(mngr: ocp.CheckpointManager, like):
    """The newest checkpoint, shaped like `like` (a state of the same config, or its shapes)."""
    step = mngr.latest_step()
    if step is None:
        raise FileNotFoundError(f"{mngr.directory}: no complete checkpoint to restore")
    abstract = jax.tree.map(ocp.utils.to_shape_dtype_struct, _fill_empty(like))
    try:
        restored = mngr.restore(step, args=ocp.args.StandardRestore(abstract))
    except Exception as err:  # noqa: BLE001 (orbax and tensorstore raise plain Exceptions on bad data)
        reason = str(err).strip().splitlines()[0][:300] if str(err).strip() else type(err).__name__
        where = f"{mngr.directory}: checkpoint {step}"
        raise ValueError(f"{where} does not match this model or is corrupt ({reason})") from None
    return jax.tree.map(lambda saved, x: jnp.zeros(x.shape, x.dtype) if x.size == 0 else saved, restored, like)
