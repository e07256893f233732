"""Train one policy on many morphologies.

    python train.py                                    # the default: a short CPU-sized PPO run
    python train.py --preset snowflake-centipede20     # a thesis experiment
    python train.py --policy.kind nervenet --morphologies walker++ --total_steps 1000000
    python train.py --preset amorpheus-walker++ --seeds 3   # three seeds vmapped in one jit
    python train.py --resume runs/default-0            # continue a stopped run exactly

Writes RUN_DIR/config.json, RUN_DIR/checkpoints (orbax), RUN_DIR/progress.csv,
RUN_DIR/tensorboard and RUN_DIR/learning_curve.png. With --seeds S > 1, RUN_DIR/config.json
describes the whole run and RUN_DIR/seed_<n>/ holds each seed as a run folder of its own (eval.py
takes them as seeds). Data-parallel over all local devices unless --devices says otherwise.
"""

from __future__ import annotations

import amorph.xla_flags  # (first: a CPU flag MJX needs must be set before JAX starts)

# isort: split
import concurrent.futures  # noqa: E402
import dataclasses  # noqa: E402
import functools
import pathlib
import signal
import sys
import threading
import time
import warnings
from typing import NamedTuple

import jax  # noqa: E402
import numpy as np  # noqa: E402

import envs  # noqa: E402
from amorph import checkpoint, programs  # noqa: E402
from amorph import config as config_lib
from amorph.algos.ppo import PPO  # noqa: E402
from amorph.algos.td3 import TD3  # noqa: E402
from amorph.logging import RunLogger, line, merged  # noqa: E402
from amorph.models import make_policy, sweep_spec  # noqa: E402
from amorph.parallel import DEVICE_AXIS, Lifted, free_bytes, settled  # noqa: E402

LEARNERS = {"ppo": PPO, "td3": TD3}

# JAX's own time spans (jax.monitoring) of tracing and of compiling, or loading from the persistent
# cache: the start-up line says how much of building the state went on them.
_TIMED = {
    "/jax/core/compile/jaxpr_trace_duration": "tracing",
    "/jax/core/compile/backend_compile_duration": "compiling",
}
_watching: list[_Spans] = []


class _Spans:
    """The time one thread spends tracing and compiling inside a `with` block; a trace inside a
    trace (a jitted function called while an outer one is traced) counts once."""

    def __init__(self):
        self.thread = threading.get_ident()
        self.spans = {what: [] for what in _TIMED.values()}

    def __enter__(self):
        _watching.append(self)
        return self

    def __exit__(self, *exc):
        _watching.remove(self)

    def __str__(self) -> str:
        """What was spent, for the start-up line ("" where next to nothing)."""
        spent = {what: _union(spans) for what, spans in self.spans.items()}
        if max(spent.values()) < 0.5:
            return ""
        return f" ({spent['tracing']:.0f} s of it tracing, {spent['compiling']:.0f} s compiling or loading programs)"


def _union(spans: list[tuple[float, float]]) -> float:
    total, reach = 0.0, float("-inf")
    for start, end in sorted(spans):
        total += max(0.0, end - max(start, reach))
        reach = max(reach, end)
    return total


def _span(event: str, start_time: float, end_time: float, **_) -> None:
    for spans in _watching if event in _TIMED else ():
        if spans.thread == threading.get_ident():
            spans.spans[_TIMED[event]].append((start_time, end_time))


jax.monitoring.register_event_time_span_listener(_span)


def build(config: config_lib.Config, devices: int = 1):
    """The learner of `config` for one device's share of a run over `devices` devices."""
    env = envs.make(
        list(config.morphologies),
        num_envs=config.num_envs,
        split=config.split,
        physics=config.physics,
        episode_length=config.episode_length,
        reset_pool=config.reset_pool,
    )
    policy = make_policy(config.policy, sweep_spec(config.policy, env))
    snowflake = config.policy.kind == "snowflake"
    frozen, sweep = (config.policy.frozen, config.policy.frozen_sets) if snowflake else ((), ())
    axis = DEVICE_AXIS if devices > 1 else None
    learner = LEARNERS[config.algo]
    return learner(
        env,
        policy,
        config.learner,
        config.total_steps,
        frozen=frozen,
        axis_name=axis,
        num_devices=devices,
        frozen_sweep=sweep,
        graph_lanes=bool(config.policy.topology_sweep),
    )


def lifted(config: config_lib.Config) -> Lifted:
    """The learner of a run lifted over its lanes (seeds, and the variants of a sweep) and devices
    (config.devices resolved)."""
    seeds = [config.seed + i % config.seeds for i in range(config.lanes)]
    variants = [i // config.seeds for i in range(config.lanes)]
    return Lifted(build(config, config.devices), seeds, config.devices, variants)


class _Kept:
    """A run's lifted learner with its abstract state and its update compiled, kept for the next
    run of the same config in this process (a resume, another seed folder, a notebook's second
    call), which then neither builds the environments nor traces and compiles the update again
    (12-14 s of tracing and lowering for a small TD3 run on a 2-core CPU, per call)."""

    def __init__(self, config: config_lib.Config):
        self.runner = lifted(config)
        self.compiled = None  # the update compiled for the placed state, once a run has it
        models = [m.mj_model for m in self.runner.learner.env.morphologies]
        # one device's update is exported and kept for the next process (amorph.programs)
        keeps = config.devices == 1 and programs.enabled()
        self.key = programs.key(config.to_json(), models, pathlib.Path(__file__)) if keeps else None
        self.program = programs.stored(self.key) if self.key else None
        self._starts = None  # the environments' reset, from the kept program where there is one
        self._abstract = None

    def starts(self):
        """The lanes' environment reset for `Lifted.init`: the program an earlier process kept for
        this config (read back, not traced: 21 s of tracing for the MLP on centipede_20, 3 seeds,
        on a 2-core CPU), else `Lifted.starts()` exported now and kept; jitted as it is where
        nothing is kept (several devices, the store turned off) or the export fails."""
        if self._starts is None:
            self._starts = jitted = self.runner.starts()
            if self.key:
                name = f"{self.key}-starts"
                export = functools.partial(programs.export_starts, jitted, self.runner.reset_keys())
                program = programs.stored(name) or programs.exported_and_kept(name, "reset", export)
                if program is not None:
                    self._starts = programs.starter(program)
        return self._starts

    def abstract(self):
        if self._abstract is None:
            self._abstract = self.program.abstract if self.program else self.runner.abstract()
        return self._abstract


@functools.lru_cache(maxsize=1)  # the last config's only: its buffers and programs stay alive
def kept(config: config_lib.Config) -> _Kept:
    """`config`'s `_Kept`, made anew (and the previous config's dropped) where it is not the last."""
    return _Kept(config)


def resolve_devices(config: config_lib.Config) -> config_lib.Config:
    available = jax.local_device_count()
    if config.devices > available:
        raise ValueError(f"devices: the run uses {config.devices} devices; this machine has {available}")
    return dataclasses.replace(config, devices=config.devices or available)


def check_memory(runner: Lifted, config: config_lib.Config) -> None:
    """Refuse, before anything is allocated, a TD3 run whose replay buffers cannot fit the memory
    of its (first) device: otherwise a host runs out of memory and the process is killed without
    a word, or the accelerator fails deep inside the first allocation."""
    learner = runner.learner
    if not isinstance(learner, TD3):
        return
    need = config.lanes * learner.replay_bytes()
    device = jax.local_devices()[0]
    # a CPU's devices (forced host devices) share the host's memory: all their buffers count
    sharing = runner.devices if device.platform == "cpu" else 1
    free = free_bytes(device)
    if free is not None and sharing * need > free:
        where = f"{sharing} cpu devices share" if sharing > 1 else f"{device.platform} device 0 has"
        raise ValueError(
            f"td3.replay_size: {config.lanes} {'lane' if config.policy.frozen_sweep else 'seed'}(s) x "
            f"{len(learner.env.morphologies)} morphologies x "
            f"{config.td3.replay_size:,} transitions need {need / 2**30:.1f} GiB of replay buffer on each "
            f"device, and {where} {free / 2**30:.1f} GiB free; lower td3.replay_size or --seeds"
        )


def _compile_update_meanwhile(held: _Kept, like) -> concurrent.futures.Future:
    """Compile the update from the state's shapes in a thread while the initial state is built
    (or restored). The training loop calls that program itself (`_Update`), so the update is
    traced once, not again on its first call (23 s of tracing for Snowflake on centipede_20, 3
    seeds); it also lands in the persistent compilation cache. `like`: the state's shapes where
    known (None: traced in the thread). A program an earlier run of this config compiled is
    taken as it is; an update an earlier process exported (`amorph.programs`) is read back, not traced."""
    if held.compiled is not None:
        done = concurrent.futures.Future()
        done.set_result(held.compiled)
        return done
    pool = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="compile-update")
    runner = held.runner

    def compile_update():  # for the state as `place` puts it
        if held.program is None:
            shapes = held.abstract() if like is None else like
            if held.key is not None:
                export = functools.partial(programs.export, runner.update(), runner.placed(shapes))
                held.program = programs.exported_and_kept(held.key, "update", export)
            if held.program is None:
                return runner.update().lower(runner.placed(shapes)).compile()
        return programs.caller(held.program).lower(runner.placed(held.program.abstract)).compile()

    future = pool.submit(compile_update)
    pool.shutdown(wait=False)
    return future


def _wait(future: concurrent.futures.Future):
    """The update compiled ahead of time, or None where that failed."""
    try:
        return future.result()
    except Exception as err:  # noqa: BLE001 (only a head start: the first update compiles anyway)
        print(f"(compiling the update ahead of time failed, it compiles on first use: {err})", flush=True)
        return None


class _Update:
    """The update compiled ahead of time while it takes the state, else the jitted update (which
    traces and compiles its own program, or finds it in the persistent cache). A compiled program
    checks its arguments' shapes, dtypes and placement before it runs, so a state it refuses is
    neither run nor donated."""

    def __init__(self, compiled, jitted):
        self.compiled, self.jitted = compiled, jitted

    def __call__(self, state):
        if self.compiled is not None:
            try:
                return self.compiled(state)
            except (TypeError, ValueError) as err:
                print(f"(the update compiled ahead does not take this state; it compiles anew: {err})", flush=True)
                self.compiled = None
        return self.jitted(state)


def run(
    config: config_lib.Config,
    run_dir: pathlib.Path,
    resume: bool,
    max_updates: int | None = None,
    stop_at_steps: int | None = None,
    log_every: int = 1,
):
    """Train until the run's total_steps, or sooner: after `max_updates` more updates, or at the
    first update that brings the run (counted from its start, across resumes) to `stop_at_steps`
    env steps; log once per `log_every` updates (and at each checkpoint). Returns the state (with
    leading [devices, seeds] axes where there are several)."""
    if log_every < 1:
        raise ValueError(f"--log-every must be >= 1, got {log_every}")
    if max_updates is not None and max_updates < 0:
        raise ValueError(f"--max-updates must be >= 0, got {max_updates}")
    if stop_at_steps is not None and stop_at_steps < 1:
        raise ValueError(f"--stop-at-steps must be positive, got {stop_at_steps}")
    amorph.xla_flags.use_compilation_cache()
    began = time.perf_counter()
    config = resolve_devices(config)
    run_dir = pathlib.Path(run_dir)
    held = kept(config)
    runner = held.runner
    learner = runner.learner
    check_memory(runner, config)
    built = time.perf_counter()
    with _Spans() as spans:  # this thread's tracing and compiling while the state is built
        dirs = checkpoint.seed_dirs(config, run_dir)
        managers = [checkpoint.manager(d) for d in dirs]
        like = held.abstract() if resume else None
        warming = _compile_update_meanwhile(held, like)
        if resume:
            state = _restore(runner, managers, dirs, like, held.starts)
        else:
            state = runner.init(held.starts())
            checkpoint.write_config(run_dir, config)
            if config.lanes > 1:
                for i, d in enumerate(dirs):
                    checkpoint.write_config(d, config.lane(i))
    initialised = time.perf_counter()
    multi = config.lanes > 1
    start = _updates(state) if resume else None
    loggers = [
        RunLogger(d, learner.env.names, resume, learner.LOSSES, learner.SHOWN, echo=not multi, from_update=start)
        for d in dirs
    ]
    held.compiled = _wait(warming)
    update = _Update(held.compiled, runner.update())
    compiled = time.perf_counter()
    p = config.policy
    sets = p.frozen_sweep or p.topology_sweep
    what = "frozen sets" if p.frozen_sweep else "topologies"
    sweep = f" x {len(sets)} {what} ({', '.join(sets)})" if sets else ""
    print(
        f"{learner.env.batch_size} environments over {learner.env.names} on each of {config.devices} device(s), "
        f"{config.seeds} seed(s){sweep}; {config.algo} with a {config.policy.kind} policy; "
        f"{learner.num_updates} updates of {learner.steps_per_update} steps; run folder {run_dir}\n"
        f"start-up {compiled - began:.0f} s: environments and model {built - began:.0f} s, "
        f"{'restored' if resume else 'initial'} state {initialised - built:.0f} s{spans}, "
        f"update compiled {compiled - initialised:.0f} s after that (it compiles while the state is built)",
        flush=True,
    )
    names = [d.parent.name if sets else "" for d in dirs]  # a sweep's lanes: RUN/<variant>/seed_<n>
    when = _When(config.checkpoint_every, max_updates, stop_at_steps, log_every)
    state = _train(runner, update, state, loggers, managers, dirs, names, when)
    curves = [str(logger.plot()) for logger in loggers]
    newest = pathlib.Path(dirs[0]) / "checkpoints" / str(managers[0].latest_step())  # as the run folder was given
    print(f"learning curve: {', '.join(curves)}; checkpoint: {newest}")
    return state


def _save(runner, managers, dirs, state) -> None:
    """Checkpoint and portable export of every seed at the state's update."""
    n = _updates(state)
    for i, (mngr, d) in enumerate(zip(managers, dirs, strict=True)):
        part = runner.seed_slice(state, i)
        checkpoint.save(mngr, n, part)
        checkpoint.save_portable(d, n, part)


class _When(NamedTuple):
    every: int  # updates between checkpoints
    max_updates: int | None  # updates in this process
    stop_at: int | None  # env steps of the run
    log_every: int  # updates per logged row


def _train(runner, update, state, loggers, managers, dirs, names, when: _When):
    """The update loop: log every `log_every` updates (a row over those updates) and before each
    checkpoint; checkpoint every `every` updates, at the end, and when asked to stop (SIGTERM,
    Ctrl-C, `max_updates` done here, `stop_at` env steps reached). With several lanes it shows the
    mean over each group of lanes of one name (a sweep's variant)."""
    every, max_updates, stop_at, log_every = when
    learner = runner.learner
    groups = {name: [i for i, n in enumerate(names) if n == name] for name in dict.fromkeys(names)}
    done_here = 0
    window = []  # the metrics of the updates not yet logged
    stop = _StopRequest()

    def flush():
        if not window:
            return
        n, steps = _updates(state), _first(state.env_steps)
        row_metrics = merged(window)
        window.clear()
        rows = [
            logger.log(n, steps, runner.seed_slice(row_metrics, i, device_axis=False))
            for i, logger in enumerate(loggers)
        ]
        for name, lanes in groups.items() if len(rows) > 1 else ():
            with warnings.catch_warnings():  # a column no seed has yet (no finished episode) stays nan
                warnings.simplefilter("ignore", RuntimeWarning)
                mean = {k: float(np.nanmean([rows[i][k] for i in lanes])) for k in rows[0]}
            mean.update(update=n, env_steps=steps)
            shown = f"  (mean of {len(lanes)} seeds{', ' if name else ''}{name})"
            print(line(mean, learner.SHOWN, shown), flush=True)

    try:
        while _updates(state) < learner.num_updates and (max_updates is None or done_here < max_updates):
            if stop.requested:
                print(f"stopping on {stop.requested}: checkpoint at update {_updates(state)}", flush=True)
                break
            if stop_at is not None and _first(state.env_steps) >= stop_at:
                print(
                    f"stopping at {_first(state.env_steps):,} env steps (--stop-at-steps {stop_at:,}): "
                    f"checkpoint at update {_updates(state)}; --resume goes on to the run's total_steps",
                    flush=True,
                )
                break
            state, metrics = settled(update(state))
            done_here += 1
            n = _updates(state)
            window.append(jax.device_get(metrics))
            saving = n % every == 0 or n == learner.num_updates
            if saving or n % log_every == 0:
                flush()
            if saving:
                _save(runner, managers, dirs, state)
        flush()
        if _updates(state) != managers[0].latest_step():  # stopped between checkpoints
            _save(runner, managers, dirs, state)
    finally:
        stop.release()
    return state


class _StopRequest:
    """SIGTERM or Ctrl-C during training: finish the update in flight, write a checkpoint, return
    (so the run resumes from where it stopped). A second signal stops at once."""

    SIGNALS = (signal.SIGTERM, signal.SIGINT)

    def __init__(self):
        self.requested = None
        self.previous = {}
        if threading.current_thread() is threading.main_thread():  # handlers only install there
            self.previous = {sig: signal.signal(sig, self._handle) for sig in self.SIGNALS}

    def _handle(self, signum, frame):
        self.requested = signal.Signals(signum).name
        for sig, handler in self.previous.items():
            signal.signal(sig, handler)

    def release(self):
        for sig, handler in self.previous.items():
            if signal.getsignal(sig) == self._handle:
                signal.signal(sig, handler)


def _restore(runner, managers, dirs, like, starts=None):
    """The newest saved state: the whole checkpoint, or, where the run folder came without its
    checkpoints (or they are older), the portable export with fresh environments (reset by
    `starts()`, where given, else by `runner.starts()`)."""
    source = checkpoint.resume_source(dirs)
    if source == "checkpoint":
        return runner.stack_seeds([checkpoint.restore(m, runner.seed_slice(like, i)) for i, m in enumerate(managers)])
    if source is None:
        raise FileNotFoundError(f"{managers[0].directory}: no complete checkpoint (or portable export) to restore")
    fresh = runner.init(starts() if starts else None)
    parts = [checkpoint.restore_portable(d, runner.seed_slice(fresh, i)) for i, d in enumerate(dirs)]
    update = checkpoint.latest_portable(dirs[0])
    lean = any(checkpoint.portable_is_lean(d) for d in dirs)
    learner = "the parameters as saved, targets set to them and a fresh optimiser" if lean else "the learner as saved"
    print(
        f"resumed from the {'lean ' if lean else ''}portable export of update {update} "
        f"({checkpoint.portable_dir(dirs[0])}): {learner}, the environments from fresh start states"
        + (" and an empty replay buffer" if hasattr(fresh, "replay") else ""),
        flush=True,
    )
    return runner.stack_seeds(parts)


def _first(x) -> int:
    return int(np.asarray(jax.device_get(x)).reshape(-1)[0])


def _updates(state) -> int:
    return _first(state.update)


def main(argv=None) -> None:
    args = config_lib.parser(__doc__.splitlines()[0]).parse_args(argv)
    try:
        if args.resume:
            changed = config_lib.given(args) + (["--run-dir"] if args.run_dir else [])
            if changed:
                raise ValueError(
                    f"--resume continues {args.resume} with the config it started with ({args.resume}/config.json), "
                    f"which {', '.join(changed)} would change; leave them out "
                    "(--max-updates, --stop-at-steps and --log-every may stay)"
                )
            run_dir = pathlib.Path(args.resume)
            config = checkpoint.read_config(run_dir)
        else:
            config = config_lib.from_args(args)
            run_dir = pathlib.Path(args.run_dir or f"runs/{args.preset}-{config.seed}")
        run(
            config,
            run_dir,
            resume=bool(args.resume),
            max_updates=args.max_updates,
            stop_at_steps=args.stop_at_steps,
            log_every=args.log_every,
        )
    except (ValueError, FileNotFoundError) as err:
        sys.exit(f"error: {err}")


if __name__ == "__main__":
    main()
