"""amorph.checkpoint's portable exports, on a tiny state (no environment, no training)."""

import dataclasses

import numpy as np
from flax import serialization

from amorph import checkpoint


@dataclasses.dataclass
class _State:
    params: dict
    replay: np.ndarray  # in NOT_PORTABLE: left out of the export


def test_save_portable_keeps_the_newest_two_and_leaves_other_files_alone(tmp_path):
    folder = checkpoint.portable_dir(tmp_path)
    folder.mkdir(parents=True)
    (folder / "best.msgpack").write_bytes(b"a user's file")  # not an update: neither counted nor pruned
    for step in (5, 10, 20):
        state = _State(params={"w": np.full(3, float(step))}, replay=np.zeros(1000))
        path = checkpoint.save_portable(tmp_path, step, state)
    assert path == folder / "20.msgpack"
    assert sorted(p.name for p in folder.iterdir()) == ["10.msgpack", "20.msgpack", "best.msgpack"]
    assert checkpoint.latest_portable(tmp_path) == 20
    assert checkpoint.latest_export(tmp_path) == path
    assert (folder / "best.msgpack").read_bytes() == b"a user's file"
    saved = serialization.msgpack_restore((folder / "20.msgpack").read_bytes())
    assert set(saved) == {"params"}  # the replay buffer is not exported
    np.testing.assert_array_equal(saved["params"]["w"], np.full(3, 20.0))


def test_latest_portable_is_none_without_exports(tmp_path):
    assert checkpoint.latest_portable(tmp_path) is None
    assert checkpoint.latest_export(tmp_path) is None
