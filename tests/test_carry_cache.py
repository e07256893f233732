"""bench/carry_cache.py on small caches of random (incompressible) bytes, so that sizes are known:
a call's entries merged over its card's, parts as split(1) writes them, and the least recently
used entries dropped first, of whichever card, until .carry fits its room."""

import io
import pathlib
import random
import subprocess
import sys
import tarfile

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "bench"))

import carry_cache  # noqa: E402

KB = 1024


def blob(seed: int, size: int) -> bytes:
    return random.Random(seed).randbytes(size)


def write_cache(folder: pathlib.Path, files: dict[str, bytes], mtime: int | dict[str, int]) -> None:
    """A cache as bench/gpu_experiments.sh returns it: `jobcache/...` files in one .tgz, written
    at `mtime` (one for all, or one per file)."""
    folder.mkdir(parents=True, exist_ok=True)
    out = io.BytesIO()
    with tarfile.open(fileobj=out, mode="w:gz") as tar:
        for name, data in files.items():
            info = tarinfo(name, data)
            info.mtime = mtime[name] if isinstance(mtime, dict) else mtime
            tar.addfile(info, io.BytesIO(data))
    (folder / "jobcache.tgz.part-aa").write_bytes(out.getvalue())


def tarinfo(name: str, data: bytes) -> tarfile.TarInfo:
    info = tarfile.TarInfo(f"jobcache/{name}")
    info.size = len(data)
    return info


def names(folder: pathlib.Path) -> set[str]:
    return {n.removeprefix("jobcache/") for n in carry_cache.read_card(folder)}


def test_a_calls_entries_go_over_its_cards_and_are_marked_used(tmp_path):
    carry = tmp_path / ".carry"
    write_cache(carry / "H100", {"a-cache": b"old", "b-cache": b"kept"}, mtime=1_000)
    write_cache(tmp_path / "call", {"a-cache": b"new", "c-cache": b"added"}, mtime=5_000)
    assert (
        carry_cache.main(
            ["--carry", str(carry), "--room", str(10**6), "--card", "H100", "--call", str(tmp_path / "call")]
        )
        == 0
    )
    entries = carry_cache.read_card(carry / "H100")
    assert {n: e.data for n, e in entries.items()} == {
        "jobcache/a-cache": b"new",
        "jobcache/b-cache": b"kept",
        "jobcache/c-cache": b"added",
    }
    assert entries["jobcache/b-cache"].used == 1_000  # never came back: used when it was written
    assert entries["jobcache/a-cache"].used == entries["jobcache/c-cache"].used > 5_000  # now
    # GNU tar unpacks it as the device does, making the folders the entries lie in
    cache = tmp_path / "unpacked"
    cache.mkdir()
    parts = sorted((carry / "H100").glob("jobcache.tgz.part-*"))
    subprocess.run(["tar", "-xzf", "-", "-C", str(cache)], input=b"".join(p.read_bytes() for p in parts), check=True)
    assert (cache / "jobcache" / "c-cache").read_bytes() == b"added"
    # a fit with room to spare writes nothing again
    written = {p: p.stat().st_mtime_ns for p in (carry / "H100").iterdir()}
    assert carry_cache.main(["--carry", str(carry), "--room", str(10**6)]) == 0
    assert {p: p.stat().st_mtime_ns for p in (carry / "H100").iterdir()} == written


def test_a_large_cache_is_split_into_parts_that_join(tmp_path, monkeypatch):
    monkeypatch.setattr(carry_cache, "PART_BYTES", 10 * KB)
    files = {f"{i}-cache": blob(i, 8 * KB) for i in range(4)}
    entries = {f"jobcache/{n}": carry_cache.Entry(d, tarinfo(n, d), 1.0) for n, d in files.items()}
    carry_cache.write_card(tmp_path / "card", entries)
    parts = [p.name for p in carry_cache.parts(tmp_path / "card")]
    assert parts == ["jobcache.tgz.part-aa", "jobcache.tgz.part-ab", "jobcache.tgz.part-ac", "jobcache.tgz.part-ad"]
    assert {n.removeprefix("jobcache/"): e.data for n, e in carry_cache.read_card(tmp_path / "card").items()} == files


def test_the_least_recently_used_entries_go_first_whatever_their_card(tmp_path):
    """Two cards of 3 x 20 kB each, and a room of about 90 kB: the H100's two entries last used
    longest ago go, then nothing more; the H200's, which came back in the call, all stay."""
    carry = tmp_path / ".carry"
    h100 = {"finished-job-update": blob(1, 20 * KB), "finished-job-reset": blob(2, 20 * KB)}
    h100["running-job-update"] = blob(3, 20 * KB)
    write_cache(
        carry / "H100",
        h100,
        mtime={"finished-job-update": 1_000, "finished-job-reset": 1_000, "running-job-update": 3_000},
    )
    (carry / "H100" / "stack.txt").write_text("driver 1\n")
    write_cache(tmp_path / "call", {f"h200-{i}": blob(10 + i, 20 * KB) for i in range(3)}, mtime=9_000)
    assert carry_cache.folder_bytes(carry / "H100") > 60 * KB

    assert (
        carry_cache.main(
            ["--carry", str(carry), "--room", str(90 * KB), "--card", "H200", "--call", str(tmp_path / "call")]
        )
        == 0
    )

    assert names(carry / "H100") == {"running-job-update"}
    assert names(carry / "H200") == {"h200-0", "h200-1", "h200-2"}
    assert (carry / "H100" / "stack.txt").read_text() == "driver 1\n"  # a card's other files stay
    total = sum(carry_cache.folder_bytes(f) for f in carry.iterdir())
    assert total <= 90 * KB


def test_a_card_left_with_no_entry_goes_and_a_room_too_small_for_any_leaves_none(tmp_path, capsys):
    carry = tmp_path / ".carry"
    write_cache(carry / "H100", {"old": blob(1, 20 * KB)}, mtime=1_000)
    write_cache(carry / "H200", {"new": blob(2, 20 * KB)}, mtime=2_000)
    (carry / "H100" / "stack.txt").write_text("driver 1\n")
    assert carry_cache.main(["--carry", str(carry), "--room", str(30 * KB)]) == 0
    assert not (carry / "H100").exists()
    assert names(carry / "H200") == {"new"}
    # the checkout and .whl alone past the limit: no cache at all, and said so
    assert carry_cache.main(["--carry", str(carry), "--room", "-5"]) == 0
    assert list(carry.iterdir()) == []
    assert "no compilation cache fits the -5 bytes" in capsys.readouterr().out


def test_card_and_call_go_together(tmp_path):
    with pytest.raises(SystemExit):
        carry_cache.main(["--carry", str(tmp_path), "--room", "1", "--card", "H100"])
