"""The traced update kept across processes (amorph.programs): read back, not traced, and the same."""

import concurrent.futures
import copy
import dataclasses
import os
import pathlib
import pickle
import shutil
import time

import jax
import jax.numpy as jnp
import numpy as np
from conftest import tiny_config

import train
from amorph import checkpoint, programs
from amorph.parallel import Lifted
from envs import morphology

TINY = tiny_config()
ROOT = pathlib.Path(__file__).resolve().parent.parent


def _resume(run_dir: pathlib.Path, **kwargs):
    train.kept.cache_clear()  # as a new process would: nothing of the last run held
    return train.run(checkpoint.read_config(run_dir), run_dir, resume=True, **kwargs)


def _kept_file(config) -> pathlib.Path:
    name = train.kept(train.resolve_devices(config)).key
    return pathlib.Path(jax.config.jax_compilation_cache_dir) / programs.STORE / f"{name}.pkl"


def _refuse(*args, **kwargs):
    raise RuntimeError("refused here")


def test_a_resume_reads_the_kept_update_and_trains_as_the_jitted_one(tmp_path, monkeypatch, capsys):
    """A run keeps its exported update; a resume in a new process reads it back (neither the
    state's shapes nor the update traced) and trains bit for bit as a resume that jits the update
    as it is, environments and all."""
    config = dataclasses.replace(TINY, seed=11)  # a key of its own: kept by this test's first run
    train.run(config, tmp_path / "read", resume=False, max_updates=1)
    assert _kept_file(config).is_file()
    shutil.copytree(tmp_path / "read", tmp_path / "jitted")
    capsys.readouterr()
    with monkeypatch.context() as m:
        m.setattr(Lifted, "abstract", _refuse)
        m.setattr(programs, "export", _refuse)
        read = _resume(tmp_path / "read", max_updates=1)
    assert "compiles anew" not in capsys.readouterr().out
    with monkeypatch.context() as m:
        m.setattr(programs, "stored", lambda name: None)
        m.setattr(programs, "export", _refuse)
        jitted = _resume(tmp_path / "jitted", max_updates=1)
    assert "cannot be exported for the next run, it is jitted as it is: refused here" in capsys.readouterr().out
    assert int(read.update) == int(jitted.update) == 2
    for a, b in zip(jax.tree.leaves(read), jax.tree.leaves(jitted), strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_update_is_jitted_as_it_is_where_keeping_is_off_or_the_run_spans_devices(monkeypatch):
    assert train.kept(train.resolve_devices(TINY)).key is not None
    monkeypatch.setenv("AMORPH_KEEP_UPDATE", "0")
    train.kept.cache_clear()
    assert train.kept(train.resolve_devices(TINY)).key is None
    monkeypatch.delenv("AMORPH_KEEP_UPDATE")
    train.kept.cache_clear()
    assert train._Kept(dataclasses.replace(TINY, devices=2)).key is None  # shard_map: traced as before


def test_a_kept_update_that_cannot_be_read_is_traced_anew(tmp_path, capsys):
    config = dataclasses.replace(TINY, seed=12)
    train.run(config, tmp_path / "run", resume=False, max_updates=1)
    path = _kept_file(config)
    path.write_bytes(b"torn")
    resumed = _resume(tmp_path / "run", max_updates=1)
    assert int(resumed.update) == 2
    assert f"(the kept program {path} cannot be read, it is traced anew" in capsys.readouterr().out
    assert programs.stored(path.stem) is not None  # kept again by the resume


def test_the_key_follows_the_config_the_models_the_code_and_jax_settings(tmp_path):
    models = [morphology.load("cheetah_2_back").mj_model]
    entry = ROOT / "train.py"
    name = programs.key(TINY.to_json(), models, entry)
    assert name == programs.key(TINY.to_json(), models, entry)
    assert name != programs.key(dataclasses.replace(TINY, seed=1).to_json(), models, entry)
    heavier = copy.deepcopy(models[0])
    heavier.body_mass[1] += 0.5
    assert name != programs.key(TINY.to_json(), [heavier], entry)
    edited = tmp_path / "train.py"
    edited.write_bytes(entry.read_bytes() + b"\n# edited\n")
    assert name != programs.key(TINY.to_json(), models, edited)
    with jax.default_matmul_precision("highest"):
        assert name != programs.key(TINY.to_json(), models, entry)


def test_kept_programs_round_trip_and_only_the_newest_stay(tmp_path, monkeypatch):
    """export -> keep -> stored -> caller computes what the function does, donating its input;
    the store keeps the newest KEEP programs and sweeps away files that a killed writer left."""
    monkeypatch.setattr(programs, "_folder", lambda: tmp_path)
    x = jax.ShapeDtypeStruct((3,), jnp.float32)
    program = programs.export(lambda s: ({"v": 2 * s["v"]}, {"sum": s["v"].sum()}), {"v": x})
    (tmp_path / "torn.tmp").write_bytes(b"half")
    os.utime(tmp_path / "torn.tmp", (0, 0))  # left by a writer killed long ago
    (tmp_path / "writing.tmp").write_bytes(b"half")  # another process's, being written now
    for i in range(programs.KEEP + 2):  # older programs first
        programs.keep(f"p{i}", program)
        os.utime(tmp_path / f"p{i}.pkl", (i, i))
    programs.keep("newest", program)
    names = {p.stem for p in tmp_path.glob("*.pkl")}
    assert len(names) == programs.KEEP and "newest" in names and "p0" not in names and "p1" not in names
    assert [p.name for p in tmp_path.glob("*.tmp")] == ["writing.tmp"]
    back = programs.stored("newest")
    assert pickle.loads((tmp_path / "newest.pkl").read_bytes())[0] == [x]
    state = {"v": jnp.arange(3.0)}
    new, metrics = programs.caller(back)(state)
    np.testing.assert_array_equal(new["v"], [0.0, 2.0, 4.0])
    assert float(metrics["sum"]) == 3.0 and state["v"].is_deleted()
    assert programs.stored("absent") is None


def test_a_store_that_cannot_be_written_loses_only_the_head_start(tmp_path, monkeypatch, capsys):
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    monkeypatch.setattr(programs, "_folder", lambda: blocked / "store")
    x = jax.ShapeDtypeStruct((2,), jnp.float32)
    programs.keep("p", programs.export(lambda s: (s, {}), x))
    assert "cannot be written to" in capsys.readouterr().out and programs.stored("p") is None


def test_a_new_process_reads_the_kept_reset_and_starts_from_the_jitted_resets_states(monkeypatch, capsys):
    """The environments' reset of a run's lanes is exported and kept beside its update; a new
    process reads it back instead of tracing it and makes, bit for bit, the start states of the
    reset jitted as it is (`Lifted.starts`)."""
    config = train.resolve_devices(dataclasses.replace(TINY, seed=13, seeds=2))
    train.kept.cache_clear()
    made = train.kept(config).starts()  # exported now, and kept
    path = _kept_file(config).with_name(f"{train.kept(config).key}-starts.pkl")
    assert path.is_file()
    train.kept.cache_clear()
    with monkeypatch.context() as m:
        m.setattr(programs, "export_starts", _refuse)
        held = train.kept(config)
        read = held.starts()
    keys = held.runner.reset_keys()
    assert keys.shape == (2, 2)
    expected = jax.tree.leaves(held.runner.starts()(keys))
    for starts in (read, made):
        for a, b in zip(jax.tree.leaves(starts(keys)), expected, strict=True):
            np.testing.assert_array_equal(a, b)
    train.kept.cache_clear()
    with monkeypatch.context() as m:  # nothing kept and the export refused: jitted as it is
        m.setattr(programs, "stored", lambda name: None)
        m.setattr(programs, "export_starts", _refuse)
        held = train.kept(config)
        assert held.starts() is held.runner.starts()
    printed = capsys.readouterr().out
    assert "the reset cannot be exported for the next run, it is jitted as it is: refused here" in printed
    train.kept.cache_clear()


def test_the_start_up_line_counts_this_threads_tracing_and_compiling_once():
    """Overlapping spans (a trace inside a trace) count once; another thread's compiling is not
    this thread's."""
    assert train._union([(0.0, 10.0), (2.0, 3.0), (12.0, 13.0), (12.5, 14.0)]) == 12.0
    with train._Spans() as idle:  # this thread only waits while another compiles
        pool = concurrent.futures.ThreadPoolExecutor(1)
        pool.submit(lambda: jax.jit(jnp.cos).lower(jnp.zeros(5)).compile()).result()
    assert idle.spans == {"tracing": [], "compiling": []} and str(idle) == ""
    began = time.time()
    with train._Spans() as spans:
        jax.jit(lambda x: jax.jit(jnp.sin)(x) * 2)(jnp.zeros(9)).block_until_ready()
    took = time.time() - began
    traced, compiled = spans.spans["tracing"], spans.spans["compiling"]
    assert traced and compiled and train._union(traced) + train._union(compiled) <= took
    assert train._watching == []
