"""Data-parallel scaling of train.py over the GPUs of one host: env steps/s on 1, 2, ... devices.

Runs train.py once per device count with the same per-device batch (the train.py flags after
`--`), for --updates updates each, and reads each run's progress.csv: its steady rate (env steps
per second over all devices and seeds, leaving out the first --skip updates: the first is
untimed, and until the multi-device update stated its output shardings the second compiled
again there; 2 by default, as the earlier measurements), its start-up (process start to the end of the last
update left out), the time to --steps env steps per seed that these give, and
the scaling efficiency throughput(n) / (n x throughput(1)). Prints a Markdown table and writes
JSON lines to --out.

    python bench/scaling.py --devices 1 2 --updates 10 -- --preset snowflake-centipede20 \\
        --morphologies centipede_20 --physics fast --ppo.num_envs 1024 --ppo.rollout 32 --ppo.minibatches 128

On a CPU, XLA_FLAGS=--xla_force_host_platform_device_count=2 gives two devices to try it with.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

from amorph.logging import seed_progress, update_seconds

ROOT = pathlib.Path(__file__).resolve().parent.parent


def steady(csv: pathlib.Path, skip: int) -> tuple[float, float]:
    """(env steps per second of one seed over its updates after the first `skip`, seconds they
    took), from each update's steps and rate."""
    timed = [(steps, seconds) for update, steps, seconds in update_seconds(csv) if update > skip]
    if not timed:
        raise ValueError(f"{csv}: no update after the first {skip}; raise --updates")
    steps, seconds = (sum(x) for x in zip(*timed, strict=True))
    return steps / seconds, seconds


def measure(devices: int, updates: int, skip: int, flags: list[str], root: pathlib.Path) -> dict:
    run_dir = root / f"devices-{devices}"
    cmd = [sys.executable, "train.py", *flags, "--devices", str(devices), "--max-updates", str(updates)]
    cmd += ["--run-dir", str(run_dir)]
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"train.py on {devices} device(s) failed:\n{proc.stdout[-2000:]}{proc.stderr[-2000:]}")
    csvs = seed_progress(run_dir)
    rates, seconds = zip(*(steady(c, skip) for c in csvs), strict=True)
    return {
        "devices": devices,
        "seeds": len(csvs),
        "updates": updates,
        "steps_per_update_per_seed": update_seconds(csvs[0])[0][1],
        "env_steps_per_s": sum(rates),  # all devices and seeds
        "startup_s": wall - max(seconds),
        "wall_s": wall,
    }


def summarise(rows: list[dict], steps: int) -> list[dict]:
    """Each row with its efficiency against the one-device row (where there is one) and its time
    to `steps` env steps per seed: start-up plus steps at the steady rate of one seed."""
    one = next((r for r in rows if r["devices"] == 1), None)
    out = []
    for r in rows:
        per_seed = r["env_steps_per_s"] / r["seeds"]
        eff = r["env_steps_per_s"] / (r["devices"] * one["env_steps_per_s"]) if one else None
        out.append({**r, "efficiency": eff, "time_to_steps_s": r["startup_s"] + steps / per_seed})
    return out


def table(rows: list[dict], steps: int) -> str:
    lines = [
        f"| GPUs | env steps/s (all seeds) | efficiency | start-up | time to {steps:.0e} steps per seed |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        eff = "—" if r["efficiency"] is None else f"{r['efficiency']:.2f}"
        lines.append(
            f"| {r['devices']} | {r['env_steps_per_s']:,.0f} | {eff} | {r['startup_s']:.0f} s "
            f"| {r['time_to_steps_s'] / 60:.1f} min |"
        )
    return "\n".join(lines)


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    ours, flags = (argv[: argv.index("--")], argv[argv.index("--") + 1 :]) if "--" in argv else (argv, [])
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--devices", type=int, nargs="+", default=[1, 2])
    p.add_argument("--updates", type=int, default=10, help="updates per run")
    p.add_argument("--skip", type=int, default=2, help="first updates left out of the steady rate")
    p.add_argument("--steps", type=float, default=1e7, help="env steps per seed the time-to column is for")
    p.add_argument("--out", default=None, help="JSON lines, one per device count")
    args = p.parse_args(ours)
    if args.updates <= args.skip:
        p.error(f"--updates must be > --skip ({args.skip}): the steady rate needs an update after those")
    with tempfile.TemporaryDirectory() as root:
        runs = [measure(n, args.updates, args.skip, flags, pathlib.Path(root)) for n in args.devices]
    rows = summarise(runs, args.steps)
    print(table(rows, args.steps), flush=True)
    if args.out:
        pathlib.Path(args.out).write_text("".join(json.dumps(r) + "\n" for r in rows))


if __name__ == "__main__":
    main()
