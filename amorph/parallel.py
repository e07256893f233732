"""Seeds and devices: one learner's pure `init` / `update` lifted over both, in one jit.

A run's state carries leading axes [D, S, ...]: D devices (present only when D > 1; sharded with
`jax.shard_map`, gradients averaged over the axis `DEVICE_AXIS` inside the learner) and S seeds
(present only when S > 1; `jax.vmap`, each seed its own parameters and environments). With one
device and one seed the state is exactly the learner's own.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
from jax.sharding import NamedSharding
from jax.sharding import PartitionSpec as P

from amorph.algos.common import device_keys

DEVICE_AXIS = "devices"


def device_mesh(devices: int) -> jax.sharding.Mesh:
    """A one-axis mesh over the first `devices` local devices (axis type Auto: shard_map places
    the inputs itself)."""
    return jax.make_mesh((devices,), (DEVICE_AXIS,), axis_types=(jax.sharding.AxisType.Auto,))


def free_bytes(device: jax.Device) -> int | None:
    """What `device` can still allocate: an accelerator's pool limit less what is in use, or on a
    CPU the host's available memory (/proc/meminfo); None where neither is known."""
    stats = device.memory_stats()
    if stats and "bytes_limit" in stats:
        return stats["bytes_limit"] - stats.get("bytes_in_use", 0)
    try:
        with open("/proc/meminfo") as f:
            fields = dict(line.split(":", 1) for line in f)
        return int(fields["MemAvailable"].split()[0]) * 1024
    except (OSError, KeyError, ValueError):
        return None


def _buffers(x: jax.Array) -> tuple[int, ...]:
    return tuple(shard.data.unsafe_buffer_pointer() for shard in x.addressable_shards)


def own_buffers(tree):
    """`tree` with a fresh copy of every leaf whose device buffer an earlier leaf holds too."""
    seen: set[int] = set()

    def own(x):
        if not isinstance(x, jax.Array):
            return jnp.array(x)
        ptrs = _buffers(x)
        if seen.intersection(ptrs):
            return jnp.array(x, copy=True)
        seen.update(ptrs)
        return x

    return jax.tree.map(own, tree)


def settled(tree):
    """`tree` once every device has finished writing it. The training loops call it on each state
    before the next program over several devices takes it.

    XLA:CPU runs a launch at once only where its inputs are ready; otherwise it queues that
    device's part behind them, holding the device's admission slot. In a two-device run that hung
    (1 of 11 cold runs of the two-device test on a 2-core machine, and once in CI), one device's
    queued part sat in an all-reduce and the other device's next launch waited for its slot. With
    every state settled, 32 such runs passed. On a GPU the loop reads each update's metrics
    anyway, so the wait costs nothing there."""
    return jax.block_until_ready(tree)


class Lifted:
    """`init()` and `update(state)` of `learner` over `seeds` (PRNG seeds) and `devices`.

    The seeds axis holds a run's lanes: one per seed, or, for a frozen-set sweep, one per seed and
    set, `variants` giving each lane's index into the learner's `frozen_sweep` (None: all 0)."""

    def __init__(self, learner, seeds: list[int], devices: int, variants: list[int] | None = None):
        if devices > 1 and learner.axis_name != DEVICE_AXIS:
            raise ValueError("a data-parallel learner must be built with axis_name=DEVICE_AXIS")
        self.learner, self.seeds, self.devices = learner, list(seeds), devices
        self.variants = [0] * len(self.seeds) if variants is None else list(variants)
        if len(self.variants) != len(self.seeds):
            raise ValueError(f"{len(self.variants)} variants for {len(self.seeds)} lanes")
        self._starts = None

    @property
    def mesh(self):
        if self.devices > jax.local_device_count():
            raise ValueError(f"devices={self.devices}, but this machine has {jax.local_device_count()} device(s)")
        return device_mesh(self.devices)

    def _over_seeds(self, fn):
        """`fn` (a learner's update) over the seeds axis. A learner that branches on values every
        seed shares (its update counter: `shared`) gets them unbatched, beside the seeds' states."""
        if len(self.seeds) == 1:
            return fn
        if hasattr(self.learner, "shared"):
            return lambda state: jax.vmap(fn, in_axes=(0, None))(state, self.learner.shared(state))
        return jax.vmap(fn)

    def starts(self):
        """The environments' reset of every lane at once, one jitted program: the lanes' reset keys
        ([S, 2], or one key where there is one lane) -> their start states. `init` takes it, or a
        program of the same signature (train.py's kept one, `amorph.programs`)."""
        if self._starts is None:  # one jitted function: a second init finds its trace
            reset = self.learner.env.reset
            self._starts = jax.jit(jax.vmap(reset) if len(self.seeds) > 1 else reset)
        return self._starts

    def reset_keys(self, device=0):
        """The lanes' reset keys on `device`, as `starts` takes them."""
        keys = jnp.stack([device_keys(jax.random.PRNGKey(s), device)[0] for s in self.seeds])
        return keys if len(self.seeds) > 1 else keys[0]

    def _init_device(self, device, starts):
        keys = jnp.stack([jax.random.PRNGKey(s) for s in self.seeds])
        env_state = starts(self.reset_keys(device))
        if len(self.seeds) > 1:
            variants = jnp.asarray(self.variants, jnp.int32)
            init = self.learner.init
            return jax.vmap(lambda k, v, e: init(k, device, v, e))(keys, variants, env_state)
        return self.learner.init(keys[0], device, self.variants[0], env_state)

    def init(self, starts=None):
        """The initial state, every leaf its own buffer: `update` donates its input, and a buffer
        held twice (an environment's first observation is also its last_obs) cannot be donated.
        Only the second and later holders of a buffer are copied, so a replay buffer of many GB is
        not held twice while the state is built. `starts`: the environments' reset (`starts()`,
        made here where None).

        The environments' reset, the one costly part, is one jitted program over the lanes; the
        rest runs eagerly. Tracing the reset under the lanes' vmap at each call instead (the
        learners' own jitted reset, batched eagerly) took 28-30 s of the 34-42 s of the MLP on
        centipede_20 (3 seeds) on a 2-core CPU, at every call. Jitted whole, the orthogonal
        initialisers' batched QR factorisations (twin critics, seeds) can run two at a time and
        deadlock XLA:CPU's LAPACK thread pool on a two-core machine."""
        starts = starts or self.starts()
        if self.devices == 1:
            state = self._init_device(0, starts)
        else:
            state = jax.vmap(lambda device: self._init_device(device, starts))(jnp.arange(self.devices))
        return self.place(own_buffers(state))

    def sharding(self) -> jax.sharding.Sharding:
        """Where a state lives: the first local device, or split over the mesh's device axis."""
        if self.devices == 1:
            return jax.sharding.SingleDeviceSharding(jax.local_devices()[0])
        return NamedSharding(self.mesh, P(DEVICE_AXIS))

    def place(self, state):
        """Every leaf committed to `sharding()`, as `update` returns them. A fresh, a restored and an
        updated state then share one compiled update: jit compiles anew for every mix of committed
        and uncommitted leaves (a restored checkpoint holds both), and each mix is its own program
        in the persistent compilation cache. It returns once the copies are made: see `settled`."""
        return settled(jax.device_put(state, self.sharding()))

    def placed(self, shapes):
        """`shapes` (e.g. `abstract()`) with `sharding()`: what `place` makes of a state, to compile
        the update ahead of time."""
        where = self.sharding()
        return jax.tree.map(lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=where), shapes)

    def abstract(self):
        """Shapes and dtypes of `init()` (for restoring a checkpoint) without computing it: one
        lane's init traced (its key, device and variant abstract, as under vmap), with the axes
        that vmap adds to every leaf (devices, then seeds). Tracing the vmapped init instead
        walks the environments' reset through the batching rules too: 13-17 s against 7.5 s for
        the MLP on centipede_20 on a 2-core CPU, paid at every resume (bench/RESULTS.md)."""
        lane = jax.eval_shape(self.learner.init, jax.random.PRNGKey(0), jnp.int32(0), jnp.int32(0))
        lead = (self.devices,) * (self.devices > 1) + (len(self.seeds),) * (len(self.seeds) > 1)
        return jax.tree.map(lambda x: jax.ShapeDtypeStruct(lead + x.shape, x.dtype, weak_type=x.weak_type), lane)

    def update(self):
        """The jitted update of the whole state; metrics come back with the device axis removed."""
        step = self._over_seeds(self.learner.update)
        if self.devices == 1:
            return jax.jit(step, donate_argnums=0)

        def local(state):
            new_state, metrics = step(jax.tree.map(lambda x: x[0], state))
            return jax.tree.map(lambda x: x[None], new_state), metrics

        sharded = jax.shard_map(
            local, mesh=self.mesh, in_specs=P(DEVICE_AXIS), out_specs=(P(DEVICE_AXIS), P()), check_vma=False
        )
        # Stated, not inferred: XLA replicates an output of size zero (MJX's empty per-constraint
        # fields), and a state placed otherwise than `place` puts it would compile the update again.
        return jax.jit(sharded, donate_argnums=0, out_shardings=(self.sharding(), NamedSharding(self.mesh, P())))

    # ------------------------------------------------------------------ per-seed views
    def seed_slice(self, tree, i: int, device_axis: bool = True):
        """Seed i's part of a state (keeping its device axis) or, device_axis False, of metrics."""
        if len(self.seeds) == 1:
            return tree
        axis = 0 if self.devices == 1 or not device_axis else 1
        return jax.tree.map(lambda x: _take(x, i, axis), tree)

    def stack_seeds(self, parts: list):
        """The inverse of seed_slice over all seeds, placed as `place` does."""
        if len(parts) == 1:
            return self.place(parts[0])
        axis = 0 if self.devices == 1 else 1
        return self.place(_stacked(parts, axis))

    def replica(self, tree):
        """One device's copy of a replicated part of the state (parameters, normaliser)."""
        return tree if self.devices == 1 else jax.tree.map(lambda x: x[0], tree)


@functools.partial(jax.jit, static_argnums=1)
def _stacked(parts: list, axis: int):
    """The parts' leaves stacked along `axis`, in one program: stacked one by one, a restored
    state's 700-odd leaves each dispatch (and compile) a stack of their own."""
    return jax.tree.map(lambda *xs: jnp.stack(xs, axis), *parts)


def _take(x, i: int, axis: int):
    """x[i] along `axis`, for arrays and for the ShapeDtypeStructs of `Lifted.abstract`."""
    if isinstance(x, jax.ShapeDtypeStruct):
        return jax.ShapeDtypeStruct(x.shape[:axis] + x.shape[axis + 1 :], x.dtype)
    return jnp.take(x, i, axis=axis)
