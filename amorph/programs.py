"""A run's traced update and reset kept on disk, so its next process starts without tracing them.

JAX's persistent compilation cache keeps compiled programs, but it is keyed by the traced
program: a resume must first trace the state's shapes and the whole update before it can look
the update up. For the MLP on centipede_20 (3 seeds x 256 environments) on a 2-core CPU that took
a resume's start-up to 29-31 s, against 5-6 s with the update kept (bench/RESULTS.md), and it was
paid again by every call of a job split over calls.

Here the update of a one-device run is exported (`jax.export`: its StableHLO, 0.5 MB for that
run) with the shapes of the state it takes, under a key of everything it was traced from: the
run's config, the source of amorph, envs and train.py, each morphology's MuJoCo model as compiled
(its MJB bytes), the versions of the libraries that build it, the platform, the device count,
XLA_FLAGS and the JAX settings that change a trace (x64, matmul precision, PRNG). A change to any
of them is a new key and a fresh trace. The next process reads the program back in milliseconds,
and compiling it finds the executable in the persistent cache.

The lanes' environment reset (`Lifted.starts`, reset keys -> start states) is kept the same way,
under the update's key with `-starts` added (`export_starts`, `starter`): traced, it took 21 s of
a resume from portable exports (fresh environments) for that run, whose start-up fell from 34-36 s
to 14-15 s with it kept.

The export takes the state as its flat list of leaves (amorph's, MJX's and brax's pytree nodes
need no serialization rules of their own) and `caller` puts the tree back around it. Runs over
several devices (shard_map) are traced as before. The store is a folder in JAX's compilation
cache directory (`STORE`), written atomically, keeping the newest `KEEP` programs; deleting it
loses nothing but start-up time. A program that cannot be read, or is refused, is traced anew.
`AMORPH_KEEP_UPDATE=0` in the environment turns all of this off: the update and the reset are
jitted as they are.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import pathlib
import pickle
import time
from collections.abc import Callable
from typing import NamedTuple

import jax
import mujoco
import numpy as np

from amorph import checkpoint

STORE = "amorph-updates"
KEEP = 32  # programs kept, two a config (an update's or a reset's StableHLO is a few MB at most)
_LIBRARIES = ("jax", "jaxlib", "mujoco", "mujoco-mjx", "brax", "flax", "optax", "chex")
_SOURCES = ("amorph", "envs")  # packages whose code builds the update, beside train.py
# JAX settings that change what a trace produces (dtypes, random bits, matmul precision)
_JAX_SETTINGS = (
    "jax_enable_x64",
    "jax_default_matmul_precision",
    "jax_default_prng_impl",
    "jax_threefry_partitionable",
)


def enabled() -> bool:
    return os.environ.get("AMORPH_KEEP_UPDATE", "1") != "0"


class Program(NamedTuple):
    """An exported program and the (unplaced) shapes of the tree whose leaves it passes: the
    state an update takes and returns, or the start states a reset makes."""

    exported: jax.export.Exported  # takes and returns that tree as its list of leaves
    abstract: object  # the tree, of jax.ShapeDtypeStruct


def _digest_files(h, root: pathlib.Path) -> None:
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode())
        h.update(path.read_bytes())


def _mjb(model: mujoco.MjModel) -> bytes:
    buffer = np.empty(mujoco.mj_sizeModel(model), np.uint8)
    mujoco.mj_saveModel(model, None, buffer)
    return buffer.tobytes()


def key(config_json: str, models: list[mujoco.MjModel], entry: pathlib.Path) -> str:
    """The key of an update traced from `config_json` (the run's config, devices resolved) over
    `models` (its morphologies' MuJoCo models) by `entry` (train.py) and the packages' code."""
    h = hashlib.sha256(config_json.encode())
    for name in _SOURCES:
        _digest_files(h, pathlib.Path(__import__(name).__file__).parent)
    h.update(pathlib.Path(entry).read_bytes())
    for model in models:
        h.update(hashlib.sha256(_mjb(model)).digest())
    for lib in _LIBRARIES:
        try:
            h.update(f"{lib}={importlib.metadata.version(lib)}".encode())
        except importlib.metadata.PackageNotFoundError:
            h.update(f"{lib}=none".encode())
    h.update(f"{jax.default_backend()}|{jax.local_device_count()}|{os.environ.get('XLA_FLAGS', '')}".encode())
    h.update(repr([getattr(jax.config, name, None) for name in _JAX_SETTINGS]).encode())
    return h.hexdigest()[:32]


def export(update: Callable, placed) -> Program:
    """`update` (state -> (state, metrics)) exported for a state shaped and placed as `placed`."""
    leaves, treedef = jax.tree.flatten(placed)

    def flat(leaves):
        new, metrics = update(jax.tree.unflatten(treedef, leaves))
        return jax.tree.leaves(new), metrics

    exported = jax.export.export(jax.jit(flat))(leaves)
    shapes = [jax.ShapeDtypeStruct(x.shape, x.dtype, weak_type=x.weak_type) for x in leaves]
    return Program(exported, jax.tree.unflatten(treedef, shapes))


def export_starts(starts: Callable, keys) -> Program:
    """`starts` (the lanes' reset keys -> their start states, `Lifted.starts`) exported for `keys`."""
    made = {}

    def flat(keys):
        leaves, made["treedef"] = jax.tree.flatten(starts(keys))
        return leaves

    exported = jax.export.export(jax.jit(flat))(keys)
    shapes = [jax.ShapeDtypeStruct(x.shape, x.dtype, weak_type=x.weak_type) for x in exported.out_avals]
    return Program(exported, jax.tree.unflatten(made["treedef"], shapes))


def starter(program: Program):
    """The jitted reset of `program` (from `export_starts`), returning the start states as a tree."""
    treedef = jax.tree.structure(program.abstract)
    return jax.jit(lambda keys: jax.tree.unflatten(treedef, program.exported.call(keys)))


def caller(program: Program):
    """The jitted update of `program`, taking and donating the state as a tree."""
    treedef = jax.tree.structure(program.abstract)

    def update(state):
        leaves, metrics = program.exported.call(jax.tree.leaves(state))
        return jax.tree.unflatten(treedef, leaves), metrics

    return jax.jit(update, donate_argnums=0)


def exported_and_kept(name: str, what: str, export_it: Callable[[], Program]) -> Program | None:
    """`export_it()`, kept under `name`; None, saying so, where the export fails (the caller then
    jits `what`, the update or the reset, as it is)."""
    try:
        program = export_it()
    except Exception as err:  # noqa: BLE001 (a head start only)
        print(f"(the {what} cannot be exported for the next run, it is jitted as it is: {err})", flush=True)
        return None
    keep(name, program)
    return program


def _folder() -> pathlib.Path | None:
    cache = jax.config.jax_compilation_cache_dir
    return pathlib.Path(cache) / STORE if cache else None


def stored(name: str) -> Program | None:
    """The program kept under `name`, or None where there is none (or it cannot be read)."""
    folder = _folder()
    path = None if folder is None else folder / f"{name}.pkl"
    if path is None or not path.is_file():
        return None
    try:
        shapes, treedef, serialized = pickle.loads(path.read_bytes())
        program = Program(jax.export.deserialize(serialized), jax.tree.unflatten(treedef, shapes))
    except Exception as err:  # noqa: BLE001 (a torn or foreign file: trace instead)
        print(f"(the kept program {path} cannot be read, it is traced anew: {err})", flush=True)
        return None
    try:
        os.utime(path)  # used: the newest, the last to be dropped
    except OSError:  # dropped meanwhile by another process's keep: read all the same
        pass
    return program


def keep(name: str, program: Program) -> None:
    """Write `program` under `name`, atomically, and drop all but the newest KEEP programs."""
    folder = _folder()
    if folder is None:
        return
    try:
        shapes, treedef = jax.tree.flatten(program.abstract)
        blob = pickle.dumps((shapes, treedef, program.exported.serialize()), protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as err:  # noqa: BLE001 (only a head start for the next process)
        print(f"(the traced program {name} cannot be kept for the next run, which traces it anew: {err})", flush=True)
        return
    try:
        checkpoint.write_atomically(folder / f"{name}.pkl", blob)
    except OSError as err:  # a full or read-only disk: the run goes on, the next one traces
        print(f"(the traced program {name} cannot be written to {folder}; the next run traces it: {err})", flush=True)
        return
    kept = sorted(folder.glob("*.pkl"), key=_mtime, reverse=True)
    torn = [p for p in folder.glob("*.tmp") if time.time() - _mtime(p) > 3600]  # a writer killed mid-write
    for old in kept[KEEP:] + torn:
        old.unlink(missing_ok=True)


def _mtime(path: pathlib.Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:  # dropped meanwhile by another process (the test suite's workers share a store)
        return 0.0
