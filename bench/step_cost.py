"""Where an environment step's cost goes: compile size and time, the forward's parts, start redraws.

    python bench/step_cost.py compile --sets centipede_20 walker++
    python bench/step_cost.py forward --model centipede_20 --batch 64
    python bench/step_cost.py starts --model centipede_20 --draws 64
    python bench/step_cost.py solver --model centipede_20 walker_7_main --steps 200

`compile`: compile seconds of the jitted `MultiMorphEnv.reset` and `.step` and the step's HLO
lines (physics "fast", `--num-envs` per morphology, default 2, `--reset-pool` start states), without
a compilation cache;
`--repeats N` then times N steps. `forward`: milliseconds of one vmapped
`mjx.forward` under variants of the solver settings (timing only: the variants are not faithful).
`starts`: the fraction of raw start draws that fail the family's checks (the redraw loop's load).
`solver`: in C MuJoCo with the XML's settings, how many Newton iterations each physics step takes,
and how far cheaper solver settings move qpos in one control step (`settings_drift` of
env_throughput.py: median and worst over `--steps` control steps of random actions).
"""

from __future__ import annotations

import amorph.xla_flags  # noqa: F401  (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import argparse  # noqa: E402
import dataclasses  # noqa: E402
import time  # noqa: E402

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from env_throughput import settings_drift  # noqa: E402  (bench/ is the script's directory)
from mujoco import mjx  # noqa: E402

import envs  # noqa: E402
from envs.batch import PHYSICS  # noqa: E402


def compile_cost(names: list[str], num_envs: int = 2, repeats: int = 0, reset_pool: int | None = None) -> dict:
    """Lowering and compile time of the jitted reset and step; with `repeats`, the step's run time."""
    env = envs.make(names, num_envs=num_envs, physics="fast", reset_pool=reset_pool)
    t0 = time.perf_counter()
    reset = jax.jit(env.reset).lower(jax.random.PRNGKey(0)).compile()
    row = {
        "sets": names,
        "envs": env.batch_size,
        "reset_pool": env.reset_pool,
        "reset_compile_s": round(time.perf_counter() - t0, 1),
    }
    state = reset(jax.random.PRNGKey(0))
    actions = jnp.zeros((env.batch_size, env.max_nodes))
    t0 = time.perf_counter()
    lowered = jax.jit(env.step).lower(state, actions)
    t1 = time.perf_counter()
    step = lowered.compile()
    row |= {
        "hlo_lines": lowered.as_text().count("\n"),
        "trace_s": round(t1 - t0, 1),
        "compile_s": round(time.perf_counter() - t1, 1),
    }
    if repeats:
        state = jax.block_until_ready(step(state, actions))
        t0 = time.perf_counter()
        for _ in range(repeats):
            state = step(state, actions)
        jax.block_until_ready(state)
        row["steps_per_s"] = round(env.batch_size * repeats / (time.perf_counter() - t0))
    return row


def _disable(bit):
    return lambda m: setattr(m.opt, "disableflags", m.opt.disableflags | bit)


_VARIANTS = {
    "as used (fast)": lambda m: None,
    "contacts disabled": _disable(mujoco.mjtDisableBit.mjDSBL_CONTACT),
    "joint limits disabled": _disable(mujoco.mjtDisableBit.mjDSBL_LIMIT),
    "Newton 1 / line search 1": lambda m: (setattr(m.opt, "iterations", 1), setattr(m.opt, "ls_iterations", 1)),
    "elliptic cones": lambda m: setattr(m.opt, "cone", mujoco.mjtCone.mjCONE_ELLIPTIC),
    "CG solver": lambda m: setattr(m.opt, "solver", mujoco.mjtSolver.mjSOL_CG),
}


def forward_cost(name: str, batch: int, repeats: int = 5) -> list[dict]:
    rows = []
    for label, edit in _VARIANTS.items():
        mj = PHYSICS["fast"].apply(envs.load(name).mj_model)
        edit(mj)
        model, d0 = mjx.put_model(mj), mjx.make_data(mj)
        keys = jax.random.split(jax.random.PRNGKey(0), batch)
        d = jax.vmap(lambda k, d0=d0: d0.replace(qpos=d0.qpos + 0.01 * jax.random.normal(k, d0.qpos.shape)))(keys)
        fwd = jax.jit(jax.vmap(lambda d, model=model: mjx.forward(model, d).qacc))
        jax.block_until_ready(fwd(d))
        t0 = time.perf_counter()
        for _ in range(repeats):
            out = fwd(d)
        jax.block_until_ready(out)
        ms = (time.perf_counter() - t0) / repeats * 1000
        rows.append({"variant": label, "constraint_rows": int(d0._impl.efc_J.shape[0]), "ms": round(ms, 1)})
    return rows


def start_failures(name: str, draws: int) -> float:
    robot = envs.make([name], num_envs=1).robots[0]
    check = jax.jit(jax.vmap(lambda k: robot.start_is_terminal(robot._draw(k))))
    return float(jnp.mean(check(jax.random.split(jax.random.PRNGKey(0), draws))))


@dataclasses.dataclass(frozen=True)
class _Solver:
    """Solver settings for `settings_drift` (timing-free): Newton or CG with capped iterations."""

    iterations: int
    ls_iterations: int
    cg: bool = False

    def apply(self, mj_model):
        m = envs.Physics(iterations=self.iterations, ls_iterations=self.ls_iterations).apply(mj_model)
        if self.cg:
            m.opt.solver = mujoco.mjtSolver.mjSOL_CG
        return m


_SOLVERS = (_Solver(4, 8), _Solver(3, 6), _Solver(2, 4), _Solver(1, 8), _Solver(8, 8, True), _Solver(16, 8, True))


def newton_iterations(name: str, steps: int) -> list[int]:
    """How many physics steps took 0, 1, 2, ... solver iterations, random actions, XML settings."""
    morph = envs.load(name)
    m = morph.mj_model
    d = mujoco.MjData(m)
    counts = []
    for a in np.random.default_rng(0).uniform(-1, 1, (steps, m.nu)):
        d.ctrl[:] = a
        for _ in range(envs.FAMILIES[morph.family].frame_skip):
            mujoco.mj_step(m, d)
            counts.append(int(d.solver_niter[0]))
    return np.bincount(counts).tolist()


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="what", required=True)
    c = sub.add_parser("compile")
    c.add_argument("--sets", nargs="+", default=["centipede_20", "walker++"])
    c.add_argument("--num-envs", type=int, default=2, help="environments per morphology")
    c.add_argument("--repeats", type=int, default=0, help="then time this many steps")
    c.add_argument("--reset-pool", type=int, default=None, help="start pool per morphology (0: fresh draws)")
    f = sub.add_parser("forward")
    f.add_argument("--model", default="centipede_20")
    f.add_argument("--batch", type=int, default=64)
    s = sub.add_parser("starts")
    s.add_argument("--model", nargs="+", default=["centipede_6", "centipede_12", "centipede_20"])
    s.add_argument("--draws", type=int, default=64)
    v = sub.add_parser("solver")
    v.add_argument("--model", nargs="+", default=["centipede_20", "walker_7_main"])
    v.add_argument("--steps", type=int, default=200)
    args = p.parse_args(argv)
    if args.what == "compile":
        for name in args.sets:
            print(compile_cost([name], args.num_envs, args.repeats, args.reset_pool), flush=True)
    elif args.what == "forward":
        for row in forward_cost(args.model, args.batch):
            print(row, flush=True)
    elif args.what == "solver":
        for name in args.model:
            print({"model": name, "iterations_histogram": newton_iterations(name, args.steps)}, flush=True)
            for solver in _SOLVERS:
                drift = settings_drift(name, solver, args.steps)
                print({"model": name, **dataclasses.asdict(solver), **drift}, flush=True)
    else:
        for name in args.model:
            fraction = start_failures(name, args.draws)
            print({"model": name, "draws": args.draws, "terminal_fraction": fraction}, flush=True)


if __name__ == "__main__":
    main()
