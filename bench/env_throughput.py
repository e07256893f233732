"""Control steps per second of the MJX batch against C MuJoCo on one CPU thread.

    python bench/env_throughput.py --sets walker++ centipede_20 --batch 1024 4096 16384

For every morphology set: C MuJoCo (the XML's own solver settings, physics only, one thread) and
the MJX batch (physics, fresh kinematics, rewards, node features and auto-reset) at each batch
size and each physics preset; plus, per preset, how far its solver settings move C MuJoCo's own
trajectory (the faithfulness check: max |qpos| difference after one control step from the same
state, median and worst over 50 steps of random actions). One JSON line per measurement.
"""

from __future__ import annotations

import amorph.xla_flags  # (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import json  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import jax  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

import envs  # noqa: E402
import morphologies  # noqa: E402


def emit(row: dict, out) -> None:
    line = json.dumps(row)
    print(line, flush=True)
    if out:
        with open(out, "a") as f:
            f.write(line + "\n")


def c_mujoco_steps_per_second(names: list[str], control_steps: int) -> float:
    total_time, total_steps = 0.0, 0
    rng = np.random.default_rng(0)
    for name in names:
        morph = envs.load(name)
        m, d = morph.mj_model, mujoco.MjData(morph.mj_model)
        skip = envs.FAMILIES[morph.family].frame_skip
        actions = rng.uniform(-1, 1, (control_steps, m.nu))
        start = time.perf_counter()
        for a in actions:
            d.ctrl[:] = a
            for _ in range(skip):
                mujoco.mj_step(m, d)
            if not np.isfinite(d.qpos).all():
                mujoco.mj_resetData(m, d)
        total_time += time.perf_counter() - start
        total_steps += control_steps
    return total_steps / total_time


def settings_drift(name: str, physics: envs.Physics, steps: int = 50) -> dict:
    """One-control-step qpos difference, C MuJoCo with `physics` against the original settings."""
    morph = envs.load(name)
    ref = morph.mj_model
    alt = physics.apply(ref)
    skip = envs.FAMILIES[morph.family].frame_skip
    d_ref, d_alt = mujoco.MjData(ref), mujoco.MjData(alt)
    errors = []
    for a in np.random.default_rng(1).uniform(-1, 1, (steps, ref.nu)):
        d_alt.qpos[:], d_alt.qvel[:], d_alt.act[:] = d_ref.qpos, d_ref.qvel, d_ref.act
        d_alt.qacc_warmstart[:] = d_ref.qacc_warmstart
        d_ref.ctrl[:] = d_alt.ctrl[:] = a
        for _ in range(skip):
            mujoco.mj_step(ref, d_ref)
            mujoco.mj_step(alt, d_alt)
        errors.append(float(np.abs(d_ref.qpos - d_alt.qpos).max()))
    return {"median": float(np.median(errors)), "max": float(np.max(errors))}


def mjx_steps_per_second(names, batch: int, physics: str, horizon: int) -> dict:
    env = envs.make(names, num_envs=max(1, batch // len(names)), physics=physics)

    def rollout(state, key):
        def body(state, key):
            action = jax.random.uniform(key, (env.batch_size, env.max_nodes), minval=-1, maxval=1)
            state = env.step(state, action)
            return state, state.reward.mean()

        return jax.lax.scan(body, state, jax.random.split(key, horizon))

    run = jax.jit(rollout)
    state = jax.jit(env.reset)(jax.random.PRNGKey(0))
    start = time.perf_counter()
    state, _ = jax.block_until_ready(run(state, jax.random.PRNGKey(1)))
    compile_s = time.perf_counter() - start
    start = time.perf_counter()
    state, rewards = jax.block_until_ready(run(state, jax.random.PRNGKey(2)))
    elapsed = time.perf_counter() - start
    return {
        "steps_per_s": env.batch_size * horizon / elapsed,
        "first_call_s": compile_s,
        "envs": env.batch_size,
        "finite": bool(np.isfinite(np.asarray(rewards)).all()),
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", nargs="+", default=["walker++", "centipede_20"])
    parser.add_argument("--batch", nargs="+", type=int, default=[1024, 4096, 16384])
    parser.add_argument("--physics", nargs="+", default=["fast", "original"])
    parser.add_argument("--original-batch", type=int, default=None, help="batch for presets after the first")
    parser.add_argument("--horizon", type=int, default=100, help="control steps per timed rollout")
    parser.add_argument("--c-steps", type=int, default=2000)
    parser.add_argument("--out", default=os.environ.get("BENCH_OUT"))
    args = parser.parse_args(argv)
    amorph.xla_flags.use_compilation_cache()
    device = jax.devices()[0].device_kind
    for item in args.sets:
        names = morphologies.resolve([item], "train")
        emit(
            {"set": item, "engine": "c_mujoco_1_thread", "steps_per_s": c_mujoco_steps_per_second(names, args.c_steps)},
            args.out,
        )
        for preset in args.physics:
            emit({"set": item, "physics": preset, "drift": settings_drift(names[0], envs.PHYSICS[preset])}, args.out)
        for i, preset in enumerate(args.physics):
            sizes = args.batch if i == 0 or args.original_batch is None else [args.original_batch]
            for batch in sizes:
                row = mjx_steps_per_second(names, batch, preset, args.horizon)
                emit({"set": item, "engine": "mjx", "device": device, "physics": preset, **row}, args.out)


if __name__ == "__main__":
    sys.exit(main())
