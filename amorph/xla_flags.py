"""XLA flags that must be set before JAX starts; importing this module sets them.

On a CPU, MJX on deep kinematic trees compiles and runs tens of times slower unless XLA's CPU
fusion emitters are off. The flag is set only where no CUDA plugin for JAX is installed: XLA
builds for the GPU may not know it, and an unknown flag in XLA_FLAGS is fatal.

`use_compilation_cache()` points JAX's persistent compilation cache at one shared place.
"""

import importlib.util
import os

_CPU_FLAG = "--xla_cpu_use_fusion_emitters=false"


def _has_cuda_plugin() -> bool:
    return any(importlib.util.find_spec(name) for name in ("jax_cuda12_plugin", "jax_cuda13_plugin"))


if "XLA_FLAGS" not in os.environ and not _has_cuda_plugin():
    os.environ["XLA_FLAGS"] = _CPU_FLAG


def use_compilation_cache() -> None:
    """Keep compiled programs across processes: in $JAX_COMPILATION_CACHE_DIR where that is set,
    else in ~/.cache/amorph-jax. A run after the first then starts in seconds."""
    import jax

    default = os.path.join(os.path.expanduser("~"), ".cache", "amorph-jax")
    jax.config.update("jax_compilation_cache_dir", os.environ.get("JAX_COMPILATION_CACHE_DIR") or default)
