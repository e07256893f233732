"""Checkpoints: a run folder holds config.json and orbax steps of the whole TrainState.

orbax writes each step to a temporary folder and renames it when complete, so a stopped process
never leaves a half-written checkpoint behind; the newest complete step is the one restored.

Beside each step, `save_portable` writes the learner without its environments and replay buffer
(RUN_DIR/portable/<update>.msgpack: parameters, optimiser, normaliser, targets, random key,
counters; a few MB where the whole state of thousands of MJX environments takes GBs). A run
folder moved to another machine without its checkpoints resumes from it: the learner exactly,
the environments from fresh start states (and TD3's replay buffer empty); eval.py reads only the
export (`restore_learner`) where it is as new as the checkpoint.

A *lean* export (`lean_export`) leaves out the optimiser state and the target networks as well:
for TD3 those are three quarters of the bytes (an Amorpheus export takes 19 MB a seed, a lean one
4.8 MB), which is what moving many run folders between machines costs. TD3 resumes from one with
its parameters as saved, the targets set to them and a fresh Adam (its learning rate is
constant, so no schedule restarts); that is a warm start, not an exact resume, and train.py says so.
"""

from __future__ import annotations

import dataclasses
import json
import os
import pathlib
import tempfile

import jax
import jax.numpy as jnp
import numpy as np
import orbax.checkpoint as ocp
from flax import serialization

from amorph.config import Config


def write_atomically(path: pathlib.Path, data: bytes) -> None:
    """`data` as the file `path` (its folder made if need be): written beside it under a
    `.tmp` name and renamed, so a reader sees the old file or the whole new one, never a part."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=f"{path.suffix}.tmp")
    with os.fdopen(fd, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def write_config(run_dir: pathlib.Path, config: Config) -> None:
    write_atomically(pathlib.Path(run_dir) / "config.json", config.to_json().encode())


def read_config(run_dir: pathlib.Path) -> Config:
    path = pathlib.Path(run_dir) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"{run_dir}: no config.json; not a run folder written by train.py")
    try:
        return Config.from_json(path.read_text())
    except (json.JSONDecodeError, TypeError) as err:
        raise ValueError(f"{path}: corrupt or incompatible config ({err})") from None


def seed_dirs(config: Config, run_dir: pathlib.Path) -> list[pathlib.Path]:
    """Where each lane of a run (`config.lane(i)`) keeps its checkpoints and logs: the run folder
    itself for one seed, else RUN_DIR/seed_<n>/, and in a sweep RUN_DIR/<variant>/seed_<n>/
    (frozen-<groups> or topology-<name>: `PolicyConfig.lane_names`)."""
    run_dir = pathlib.Path(run_dir)
    if config.lanes == 1:
        return [run_dir]
    names = config.policy.lane_names or ("",)  # no sweep: the seeds' folders sit in the run folder
    return [run_dir / names[i // config.seeds] / f"seed_{config.lane(i).seed}" for i in range(config.lanes)]


def resume_source(dirs: list[pathlib.Path]) -> str | None:
    """What a run whose seeds live in `dirs` resumes from: "checkpoint" (the whole state) where
    every seed has one no older than its portable export, else "portable" where every seed has an
    export, else None."""
    exact = [manager(d).latest_step() for d in dirs]
    portable = [latest_portable(d) for d in dirs]
    if None not in exact and (None in portable or min(exact) >= max(portable)):
        return "checkpoint"
    return None if None in portable else "portable"


def resumable(config: Config, run_dir: pathlib.Path) -> bool:
    """Whether every seed of the run in `run_dir` has a checkpoint or a portable export."""
    return resume_source(seed_dirs(config, run_dir)) is not None


def manager(run_dir: pathlib.Path) -> ocp.CheckpointManager:
    options = ocp.CheckpointManagerOptions(max_to_keep=2, create=True)  # each can take GBs (replay, envs)
    # the handler named here, not on the first save or restore, so that a checkpoint's metadata
    # (its leaves' shapes) can be read before any of its arrays
    return ocp.CheckpointManager(
        pathlib.Path(run_dir).absolute() / "checkpoints", options=options, item_handlers=ocp.StandardCheckpointHandler()
    )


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
    # shapes first, from the saved metadata: on a mismatch orbax would read the arrays (GBs with a
    # replay buffer) and abandon its reads half done
    reason = _shape_mismatch(mngr, step, abstract)
    if reason is None:
        try:
            restored = mngr.restore(step, args=ocp.args.StandardRestore(abstract))
        except Exception as err:  # noqa: BLE001 (orbax and tensorstore raise plain Exceptions on bad data)
            reason = str(err).strip().splitlines()[0][:300] if str(err).strip() else type(err).__name__
        else:
            return jax.tree.map(lambda saved, x: jnp.zeros(x.shape, x.dtype) if x.size == 0 else saved, restored, like)
    raise ValueError(
        f"{mngr.directory}: checkpoint {step} does not match this model or is corrupt ({reason})"
    ) from None


def _leaf_names(tree) -> dict[str, tuple]:
    """{'a.b.0': shape} of a tree's leaves, whether its nodes are dicts, dataclasses or sequences."""
    return {
        jax.tree_util.keystr(path, simple=True, separator="."): tuple(getattr(leaf, "shape", ()) or ())
        for path, leaf in jax.tree_util.tree_leaves_with_path(tree)
    }


def _shape_mismatch(mngr: ocp.CheckpointManager, step: int, abstract) -> str | None:
    """The first leaf whose saved shape differs from this model's, named, or None (the saved tree's
    metadata unreadable, or every shape the same)."""
    try:
        saved = _leaf_names(mngr.item_metadata(step))
    except Exception:  # noqa: BLE001 (then the restore's own error stands)
        return None
    for name, shape in _leaf_names(abstract).items():
        if name in saved and saved[name] != shape:
            return f"{name} has shape {saved[name]} in the checkpoint, {shape} in this model"
    return None


NOT_PORTABLE = ("env_state", "replay")  # left out of a portable export, rebuilt afresh on resume
_KEEP_PORTABLE = 2


def _portable_fields(state) -> dict:
    return {f.name: getattr(state, f.name) for f in dataclasses.fields(state) if f.name not in NOT_PORTABLE}


def portable_dir(run_dir: pathlib.Path) -> pathlib.Path:
    return pathlib.Path(run_dir) / "portable"


def _exports(folder: pathlib.Path) -> dict[int, pathlib.Path]:
    """The exports in `folder` by update: <update>.msgpack files (a file of another name is not ours)."""
    return {int(p.stem): p for p in folder.glob("*.msgpack") if p.stem.isdigit()}


def latest_portable(run_dir: pathlib.Path) -> int | None:
    return max(_exports(portable_dir(run_dir)), default=None)


def latest_export(run_dir: pathlib.Path) -> pathlib.Path | None:
    """The path of the newest portable export in `run_dir` (None where it has none)."""
    exports = _exports(portable_dir(run_dir))
    return exports[max(exports)] if exports else None


def save_portable(run_dir: pathlib.Path, step: int, state) -> pathlib.Path:
    """Write the learner part of `state` (atomically) as update `step`; keeps the newest two."""
    folder = portable_dir(run_dir)
    data = serialization.msgpack_serialize(serialization.to_state_dict(jax.device_get(_portable_fields(state))))
    path = folder / f"{step}.msgpack"
    write_atomically(path, data)
    exports = _exports(folder)
    for old in sorted(exports)[:-_KEEP_PORTABLE]:
        exports[old].unlink()
    return path


LEAN_DROPPED = ("opt_state", "target")  # what a lean export leaves out


def lean_export(data: bytes) -> bytes:
    """The bytes of a portable export without its optimiser state and target networks (see the
    module docstring; a lean export stays as it is); for TD3 only, whose optimiser holds no
    learning-rate schedule."""
    saved = serialization.msgpack_restore(data)
    if "opt_state" in saved and "target" not in saved:
        raise ValueError("only a TD3 export (one with target networks) can be made lean")
    return serialization.msgpack_serialize({k: v for k, v in saved.items() if k not in LEAN_DROPPED})


def _read_export(path: pathlib.Path) -> dict:
    try:
        return serialization.msgpack_restore(path.read_bytes())
    except Exception as err:  # noqa: BLE001 (msgpack raises assorted errors on bad data)
        raise ValueError(f"{path} does not match this model or is corrupt ({type(err).__name__}: {err})") from None


def portable_is_lean(run_dir: pathlib.Path) -> bool:
    """Whether the newest portable export in `run_dir` is a lean one."""
    path = latest_export(run_dir)
    return path is not None and "opt_state" not in _read_export(path)


def restore_portable(run_dir: pathlib.Path, fresh):
    """`fresh` (a new initial state of the same config) with the newest portable export's learner
    fields in place of its own; its environments (and replay buffer) stay fresh. From a lean
    export, the optimiser stays fresh too and the targets are set to the saved parameters."""
    path = latest_export(run_dir)
    if path is None:
        raise FileNotFoundError(f"{portable_dir(run_dir)}: no portable export to resume from")
    saved = _read_export(path)
    target = _portable_fields(fresh)
    lean = isinstance(saved, dict) and "opt_state" not in saved and "opt_state" in target
    if lean and "target" not in target:
        raise ValueError(f"{path} is a lean export (no optimiser state); only TD3 resumes from one")
    if lean:
        target = {k: v for k, v in target.items() if k not in LEAN_DROPPED}
    try:
        loaded = serialization.from_state_dict(target, saved)
    except Exception as err:  # noqa: BLE001 (flax raises assorted errors on a mismatched tree)
        raise ValueError(f"{path} does not match this model or is corrupt ({type(err).__name__}: {err})") from None
    for (where, want), got in zip(jax.tree_util.tree_leaves_with_path(target), jax.tree.leaves(loaded), strict=True):
        if np.shape(got) != np.shape(want):
            name = jax.tree_util.keystr(where)
            raise ValueError(
                f"{path} does not match this model: {name} has shape {np.shape(got)}, not {np.shape(want)}"
            )
    loaded = jax.tree.map(lambda x, like: jnp.asarray(x, like.dtype), loaded, target)
    if lean:
        loaded["target"] = loaded["params"]
    return fresh.replace(**loaded)


def restore_learner(run_dir: pathlib.Path, like):
    """`like` (a state of the same config, or its shapes) with the learner fields of a one-seed
    run folder's newest save: its portable export where that is as new as its checkpoint (a few MB
    to read), else the whole checkpoint. For evaluating: the environments (and any replay buffer)
    are those of `like`, the shapes alone where `like` is `Lifted.abstract()`."""
    mngr = manager(run_dir)
    exact, portable = mngr.latest_step(), latest_portable(run_dir)
    if portable is not None and (exact is None or portable >= exact):
        return restore_portable(run_dir, like)
    if exact is None:
        raise FileNotFoundError(f"{run_dir}: no complete checkpoint (or portable export) to restore")
    return restore(mngr, like)


def learner_fields(state):
    """`state` without its environments and replay buffer (None in their place)."""
    return state.replace(**{f.name: None for f in dataclasses.fields(state) if f.name in NOT_PORTABLE})
