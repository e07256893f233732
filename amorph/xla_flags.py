"""XLA flags that must be set before JAX starts; importing this module sets them.

On a CPU, MJX on deep kinematic trees compiles and runs tens of times slower unless XLA's CPU
fusion emitters are off. The flag is set only where no CUDA plugin for JAX is installed: XLA
builds for the GPU may not know it, and an unknown flag in XLA_FLAGS is fatal.

Where XLA_FLAGS forces several host devices (a CPU standing in for several accelerators), the
devices share the cores, so one can reach a collective (the gradient mean) long after the other:
MJX rollouts on a loaded 2-core machine took more than XLA's 40 s, and XLA then aborts the
process. The wait is raised to 30 minutes there (`cpu_devices_flags`), and JAX's asynchronous CPU
dispatch is turned off, so that a launch whose inputs are ready runs before the call returns.
That alone did not stop a hang (one device waiting in an all-reduce, the other's next launch
waiting on XLA's admission slot): a launch whose inputs are still being written is queued all the
same. The training loops therefore also wait for each state (`amorph.parallel.settled`).

`use_compilation_cache()` points JAX's persistent compilation cache at one shared place, and has
it keep the small programs that building a state eagerly compiles too.
"""

import importlib.util
import os

_CPU_FLAG = "--xla_cpu_use_fusion_emitters=false"
_FORCED_DEVICES = "--xla_force_host_platform_device_count"
_COLLECTIVE_WAIT = (
    "--xla_cpu_collective_call_warn_stuck_timeout_seconds=300 --xla_cpu_collective_call_terminate_timeout_seconds=1800"
)


def _has_cuda_plugin() -> bool:
    return any(importlib.util.find_spec(name) for name in ("jax_cuda12_plugin", "jax_cuda13_plugin"))


def cpu_devices_flags(flags: str) -> str:
    """`flags` with the longer collective wait added where they force several host devices."""
    if _FORCED_DEVICES in flags and "collective_call_terminate_timeout" not in flags:
        return f"{flags} {_COLLECTIVE_WAIT}"
    return flags


if not _has_cuda_plugin():
    os.environ["XLA_FLAGS"] = cpu_devices_flags(os.environ.get("XLA_FLAGS", _CPU_FLAG))
    if _FORCED_DEVICES in os.environ["XLA_FLAGS"]:
        import jax  # XLA reads XLA_FLAGS when the backend starts, not at this import

        jax.config.update("jax_cpu_enable_async_dispatch", False)


def use_compilation_cache() -> None:
    """Keep compiled programs across processes: where JAX's cache is already pointed (by
    $JAX_COMPILATION_CACHE_DIR, or by the program that calls train.run, e.g. the test suite's
    temp dir), else in ~/.cache/amorph-jax. A run after the first then starts in seconds.

    Programs that compile in under a second are kept too, where JAX's threshold is still its
    default of 1 s ($JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS or a caller may set another):
    building a state eagerly compiles about 150 small ones, 10-12 s of a resume's 14-18 s start-up
    for the MLP on centipede_20 on a 2-core CPU, 6-7 s with them kept (1 MB more of cache)."""
    import jax

    if not jax.config.jax_compilation_cache_dir:
        jax.config.update("jax_compilation_cache_dir", os.path.join(os.path.expanduser("~"), ".cache", "amorph-jax"))
    if jax.config.jax_persistent_cache_min_compile_time_secs == 1.0:
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
