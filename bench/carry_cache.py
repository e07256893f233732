"""The compilation caches a device call carries, one per card, kept within what a call can carry.

bench/gpu_collect.sh merges each call's cache into its card's here and notes when each entry last
came back (a call sends back only the entries it read or wrote, bench/gpu_experiments.sh). Where
the cards' caches together would not fit a call, the entries that came back longest ago go first,
whichever card they are of: a finished job's programs rather than a whole card's cache (the
seventy-third attempt in bench/RESULTS.md lost the H100's that way to a single H200 call).

A card's folder, .carry/CARD/, holds
    jobcache.tgz.part-aa, -ab, ...  the cache, `jobcache/...` entries, in parts of 15,000,000 bytes
    used.tsv                         `epoch-seconds<TAB>entry` per entry: when a call last sent it back
    stack.txt                        the software of the call merged last (gpu_collect.sh)

    python bench/carry_cache.py --carry .carry --room BYTES [--card SLUG --call FOLDER]

merges FOLDER/jobcache.tgz.part-* into .carry/SLUG/ where given, then drops entries, least recently
used first, until every card's folder together takes at most BYTES.
"""

import argparse
import dataclasses
import io
import pathlib
import shutil
import string
import sys
import tarfile
import time
import zlib

PART_BYTES = 15_000_000  # as `split -b 15000000`: a part a device call can return
USED = "used.tsv"


@dataclasses.dataclass
class Entry:
    """One cached file: its bytes, its tar header (mode, mtime) and when a call last sent it back."""

    data: bytes
    info: tarfile.TarInfo
    used: float  # epoch seconds


def parts(folder: pathlib.Path) -> list[pathlib.Path]:
    return sorted(folder.glob("jobcache.tgz.part-*"))


def read_entries(part_files: list[pathlib.Path]) -> dict[str, Entry]:
    """The files of a cache split into parts, each `used` at its mtime until used.tsv says more."""
    packed = b"".join(p.read_bytes() for p in part_files)
    entries = {}
    with tarfile.open(fileobj=io.BytesIO(packed), mode="r:gz") as tar:
        for info in tar:
            if info.isfile():
                entries[info.name] = Entry(tar.extractfile(info).read(), info, float(info.mtime))
    return entries


def read_card(folder: pathlib.Path) -> dict[str, Entry]:
    entries = read_entries(parts(folder))
    used = folder / USED
    if used.exists():
        for line in used.read_text().splitlines():
            stamp, name = line.split("\t", 1)
            if name in entries:
                entries[name].used = float(stamp)
    return entries


def pack(entries: dict[str, Entry]) -> bytes:
    """The entries as one .tgz, in name order (GNU tar makes the folders they lie in)."""
    out = io.BytesIO()
    with tarfile.open(fileobj=out, mode="w:gz") as tar:
        for name in sorted(entries):
            tar.addfile(entries[name].info, io.BytesIO(entries[name].data))
    return out.getvalue()


def suffixes():
    """aa, ab, ... as split(1) names its parts."""
    for first in string.ascii_lowercase:
        for second in string.ascii_lowercase:
            yield first + second


def write_card(folder: pathlib.Path, entries: dict[str, Entry]) -> int:
    """Writes a card's parts and used.tsv (its other files stay); an empty card's folder goes.
    Returns the bytes the folder now takes."""
    if not entries:
        shutil.rmtree(folder, ignore_errors=True)
        return 0
    folder.mkdir(parents=True, exist_ok=True)
    for old in [*parts(folder), *folder.glob(USED)]:
        old.unlink()
    packed = pack(entries)
    for suffix, start in zip(suffixes(), range(0, len(packed), PART_BYTES), strict=False):
        (folder / f"jobcache.tgz.part-{suffix}").write_bytes(packed[start : start + PART_BYTES])
    (folder / USED).write_text("".join(f"{entries[n].used:.0f}\t{n}\n" for n in sorted(entries)))
    return folder_bytes(folder)


def folder_bytes(folder: pathlib.Path) -> int:
    return sum(f.stat().st_size for f in folder.iterdir() if f.is_file())


def merge(cards: dict[str, dict[str, Entry]], card: str, call: dict[str, Entry], now: float) -> None:
    """The call's entries over its card's, each marked used now."""
    for entry in call.values():
        entry.used = now
    cards.setdefault(card, {}).update(call)


def drop_oldest(cards: dict[str, dict[str, Entry]], excess: int) -> list[tuple[str, str]]:
    """Removes the least recently used entries, of any card, whose packed sizes (estimated one by
    one) add up to at least `excess` bytes; the oldest first, and of those the larger. Returns
    (card, entry) for each removed."""
    order = sorted(((e.used, -len(e.data), c, n) for c, es in cards.items() for n, e in es.items()))
    removed, freed = [], 0
    for _, _, card, name in order:
        if freed >= excess:
            break
        freed += len(zlib.compress(cards[card][name].data, 6)) + 512  # 512: its tar header
        del cards[card][name]
        removed.append((card, name))
    return removed


def fit(carry: pathlib.Path, cards: dict[str, dict[str, Entry]], room: int, changed: set[str]) -> list[tuple[str, str]]:
    """Writes the folders of the cards in `changed` (and of those that lose entries here), dropping
    least recently used entries until all of .carry takes at most `room` bytes, or no entry is
    left; the other folders stay as they are. Returns what was dropped."""
    dropped = []
    while True:
        for card in changed:
            write_card(carry / card, cards[card])
        total = sum(folder_bytes(f) for f in carry.iterdir() if f.is_dir())
        if total <= room or not any(cards.values()):
            return dropped
        removed = drop_oldest(cards, total - room)
        dropped += removed
        changed = {card for card, _ in removed}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--room", type=int, required=True, help="bytes all of .carry may take")
    parser.add_argument("--card", help="the card's folder name (bench/gpu_common.sh's card_slug)")
    parser.add_argument("--call", type=pathlib.Path, help="the call's folder, with jobcache.tgz.part-*")
    parser.add_argument("--carry", type=pathlib.Path, required=True, help="the folder of the cards' caches")
    args = parser.parse_args(argv)
    if (args.card is None) != (args.call is None):
        parser.error("--card and --call go together")
    args.carry.mkdir(exist_ok=True)
    cards = {f.name: read_card(f) for f in sorted(args.carry.iterdir()) if f.is_dir() and parts(f)}
    if args.call is not None:
        merge(cards, args.card, read_entries(parts(args.call)), time.time())
    dropped = fit(args.carry, cards, args.room, {args.card} if args.call is not None else set())
    for card in sorted({c for c, _ in dropped}):
        names = [n for c, n in dropped if c == card]
        print(f"dropped {len(names)} least recently used entries of {card}'s cache to fit a call")
    for card, entries in sorted(cards.items()):
        if entries:
            size = folder_bytes(args.carry / card)
            print(f"carried cache for {card}: {len(entries)} entries, {size // 1_000_000} MB")
    if not any(cards.values()):
        print(f"no compilation cache fits the {args.room} bytes a call has beside the checkout and .whl")
    return 0


if __name__ == "__main__":
    sys.exit(main())
