"""Could the centipede's torsos and hips stop colliding with the floor? What it would buy, and why not.

In MJX every possible contact is a constraint row on every step, touching or not: centipede_20's
50 floor-colliding geoms give 90 contacts (418 constraint rows with the joint limits), of which
only the 20 feet (40 contacts) carry weight in normal walking. This script measures

  census   in C MuJoCo with the original settings: how often a torso or hip capsule touches the
           floor, on steps where the episode goes on ("live") and on the step that ends it;
           three kinds of action (uniform random, bang-bang held 10 steps, sinusoids);
  cost     MJX physics steps per second of the model as it is and with only the feet colliding
           (`fast` solver settings, vmapped over --envs environments on this machine's JAX device).

    python bench/centipede_contacts.py --sizes 6 20 --episodes 300 --envs 32
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import numpy as np

import morphologies
from envs import PHYSICS


def _model(n: int):
    import mujoco  # noqa: PLC0415

    return mujoco.MjModel.from_xml_path(str(morphologies.path(f"centipede_{n}")))


def _kinds(m) -> list[str]:
    return [m.body(int(m.geom_bodyid[i])).name.rstrip("0123456789_") for i in range(m.ngeom)]


def torso_ids(m) -> list[int]:
    return [i for i in range(m.nbody) if m.body(i).name.startswith("torso_")]


def reset(m, d, rng) -> None:
    """SPEC §2.1's reset noise (without the env's redraw of start states that fail the checks)."""
    import mujoco  # noqa: PLC0415

    mujoco.mj_resetData(m, d)
    d.qpos[:] = m.qpos0 + rng.uniform(-0.1, 0.1, m.nq)
    d.qvel[:] = 0.1 * rng.standard_normal(m.nv)
    mujoco.mj_forward(m, d)


def alive(d, torsos: list[int]) -> bool:
    """SPEC §2.1's termination, negated: finite, every torso's height in (0.35, 1.15), adjacent
    torsos less than 0.45 apart in y."""
    z, y = d.xpos[torsos, 2], d.xpos[torsos, 1]
    ok = np.isfinite(d.qpos).all() and (z > 0.35).all() and (z < 1.15).all()
    return bool(ok and (np.abs(np.diff(y)) < 0.45).all())


def census(n: int, episodes: int, seed: int = 1) -> dict:
    """Floor contacts of geoms other than the feet, per physics step, split by live / final step."""
    import mujoco  # noqa: PLC0415

    m = _model(n)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    kind = _kinds(m)
    torsos = torso_ids(m)
    live, final, live_steps = collections.Counter(), collections.Counter(), 0
    for ep in range(episodes):
        reset(m, d, rng)
        phase, held = rng.uniform(0, 2 * np.pi, m.nu), np.zeros(m.nu)
        for t in range(1000):
            if ep % 3 == 0:
                d.ctrl[:] = rng.uniform(-1, 1, m.nu)
            elif ep % 3 == 1:
                held = rng.choice([-1.0, 1.0], m.nu) if t % 10 == 0 else held
                d.ctrl[:] = held
            else:
                d.ctrl[:] = np.sin(0.5 * t + phase)
            seen = collections.Counter()
            for _ in range(5):  # the family's frame skip
                mujoco.mj_step(m, d)
                for c in d.contact[: d.ncon]:
                    g = c.geom2 if m.geom_type[c.geom1] == mujoco.mjtGeom.mjGEOM_PLANE else c.geom1
                    if kind[g] != "frontFoot":
                        seen[kind[g]] += 1
            up = alive(d, torsos)
            (live if up else final).update(seen)
            if not up:
                break
            live_steps += 1
    return {
        "live_control_steps": live_steps,
        "contacts_on_live_steps": dict(live),
        "contacts_on_final_steps": dict(final),
    }


def cost(n: int, envs: int, feet_only: bool, horizon: int = 20) -> dict:
    """MJX physics steps per second (best of two timed calls after compilation)."""
    import jax  # noqa: PLC0415
    import jax.numpy as jnp  # noqa: PLC0415
    from mujoco import mjx  # noqa: PLC0415

    m = PHYSICS["fast"].apply(_model(n))
    if feet_only:
        for i, k in enumerate(_kinds(m)):
            if k not in ("frontFoot", "world"):
                m.geom_contype[i] = 0
    mx = mjx.put_model(m)
    d0 = mjx.make_data(mx)
    keys = jax.random.split(jax.random.PRNGKey(0), envs)
    ds = jax.vmap(lambda k: d0.replace(qpos=d0.qpos + jax.random.uniform(k, d0.qpos.shape, minval=-0.1, maxval=0.1)))(
        keys
    )

    @jax.jit
    def roll(ds):
        def body(ds, _):
            ds = jax.vmap(lambda x: mjx.step(mx, x.replace(ctrl=jnp.full(m.nu, 0.3))))(ds)
            return ds, None

        return jax.lax.scan(body, ds, None, length=horizon)[0]

    ds = jax.block_until_ready(roll(ds))
    best = np.inf
    for _ in range(2):
        t0 = time.perf_counter()
        ds = jax.block_until_ready(roll(ds))
        best = min(best, time.perf_counter() - t0)
    nefc = int(mjx.make_data(mx)._impl.efc_J.shape[0])
    return {"feet_only": feet_only, "constraint_rows": nefc, "physics_steps_per_s": envs * horizon / best}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[6, 20])
    p.add_argument("--episodes", type=int, default=300)
    p.add_argument("--envs", type=int, default=32)
    p.add_argument("--cost-size", type=int, default=20)
    args = p.parse_args()
    for n in args.sizes:
        print(json.dumps({"centipede": n, **census(n, args.episodes)}), flush=True)
    for feet_only in (False, True):
        row = cost(args.cost_size, args.envs, feet_only)
        print(json.dumps({"centipede": args.cost_size, "envs": args.envs, **row}), flush=True)


if __name__ == "__main__":
    main()
