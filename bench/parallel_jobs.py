"""The summary of `bench/gpu_parallel_jobs.sh`: jobs run alone and at once on one GPU.

Two uses. `--tag "MODE JOB"` stamps each line of a train.py log read from stdin with the time and
the tag (the shell script pipes every run through it). Given the stamped file, it prints a JSON
summary: per job, the median env steps/s per seed of its updates alone and together (together:
only the updates logged while all the jobs were past their start-up, so that the rates are of the
jobs side by side), and the device time of the jobs one after another, sum of 1 / rate alone, against
all at once, the slowest job's 1 / rate together (for jobs of equal steps, as figure 5.7's are; an
upper bound, since the jobs left speed up once the first is done).

    python bench/parallel_jobs.py OUT/parallel.txt
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import statistics
import sys
import time

# train.py's progress line: "update     2  steps    409,600       8209 steps/s  return ..."
UPDATE = re.compile(r"^update\s+(\d+)\s+steps\s+[\d,]+\s+(\d+) steps/s")


def stamp(tag: str) -> None:
    for line in sys.stdin:
        print(f"{time.time():.3f} {tag}: {line}", end="", flush=True)


def parse(path: pathlib.Path) -> dict[tuple[str, str], list[tuple[float, int, int]]]:
    """(mode, job) -> [(time, update, env steps/s per seed)] of its progress lines."""
    runs: dict[tuple[str, str], list[tuple[float, int, int]]] = {}
    for line in path.read_text().splitlines():
        head, _, text = line.partition(": ")
        when, mode, job = head.split(" ")
        runs.setdefault((mode, job), [])
        match = UPDATE.match(text)
        if match and int(match[2]) > 0:  # a run's first update logs no rate
            runs[(mode, job)].append((float(when), int(match[1]), int(match[2])))
    return runs


def summary(runs: dict[tuple[str, str], list[tuple[float, int, int]]]) -> dict:
    together = {job: rows for (mode, job), rows in runs.items() if mode == "together"}
    alone = {job: rows for (mode, job), rows in runs.items() if mode == "alone"}
    missing = sorted({job for runs_of in (together, alone) for job, rows in runs_of.items() if not rows})
    if missing or set(together) != set(alone):
        raise SystemExit(f"no rates logged for {missing or sorted(set(together) ^ set(alone))}: nothing to compare")
    start = max(rows[0][0] for rows in together.values())  # all past their start-up
    end = min(rows[-1][0] for rows in together.values())  # none stopped yet
    jobs = {}
    for job, rows in together.items():
        side = [rate for when, _, rate in rows if start <= when <= end]
        if not side:
            raise SystemExit(f"{job} logged no update while all the jobs were running: run them longer")
        jobs[job] = {
            "alone": statistics.median(rate for _, _, rate in alone[job]),
            "together": statistics.median(side),
            "updates_alone": len(alone[job]),
            "updates_together": len(side),
        }
    one_by_one = sum(1 / j["alone"] for j in jobs.values())
    at_once = max(1 / j["together"] for j in jobs.values())
    return {
        "jobs": jobs,
        "window_together_s": round(end - start, 1),
        "device_time_ratio": one_by_one / at_once,  # > 1: at once needs that many times less
    }


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("log", nargs="?", type=pathlib.Path, help="the stamped log of bench/gpu_parallel_jobs.sh")
    p.add_argument("--tag", help="stamp stdin's lines with the time and this tag instead")
    args = p.parse_args(argv)
    if args.tag:
        stamp(args.tag)
    elif args.log:
        print(json.dumps(summary(parse(args.log)), indent=2))
    else:
        p.error("give the stamped log, or --tag")


if __name__ == "__main__":
    main()
