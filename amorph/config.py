"""The one typed configuration of a training run, its presets, and the CLI derived from it.

Every field of every nested dataclass becomes a flag `--section.field` (for example
`--ppo.lr 1e-4`, `--policy.kind nervenet`); `--preset NAME` starts from a named preset.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import inspect
import json
import re
import threading
import types
import typing

from amorph.algos.ppo import PPOConfig
from amorph.algos.td3 import TD3Config
from amorph.models import PolicyConfig


@dataclasses.dataclass(frozen=True)
class Config:
    morphologies: tuple[str, ...] = ("cheetah_2_back", "cheetah_3_front")  # names, benchmarks or XML paths
    split: str = "train"  # which split of a benchmark name to train on
    algo: str = "ppo"  # learner: ppo or td3
    total_steps: int = 65_536  # environment steps over all morphologies (and devices)
    seed: int = 0  # PRNG seed of the run (the first seed where seeds > 1)
    seeds: int = 1  # seeds trained together, vmapped in one jit: seed, seed + 1, ...
    devices: int = 0  # data-parallel over this many local devices (0: all of them)
    physics: str = "original"  # solver settings: original, or fast (4 iterations, 8 line-search iterations)
    episode_length: int = 1000  # control steps before truncation
    reset_pool: int | None = None  # start states per morphology for auto-reset (None: max(envs, 64); 0: fresh)
    checkpoint_every: int = 10  # updates between checkpoints (and at the end)
    policy: PolicyConfig = PolicyConfig()
    ppo: PPOConfig = PPOConfig()
    td3: TD3Config = TD3Config()

    def __post_init__(self):
        if self.total_steps < 1:
            raise ValueError(f"total_steps must be >= 1, got {self.total_steps}")
        if self.split not in ("train", "test"):
            raise ValueError(f"split must be train or test, got {self.split!r}")
        if self.algo not in ("ppo", "td3"):
            raise ValueError(f"algo must be 'ppo' or 'td3', got {self.algo!r}")
        if self.reset_pool is not None and self.reset_pool < 0:
            raise ValueError(f"reset_pool must be >= 0 (0: a fresh start state at every reset), got {self.reset_pool}")
        if self.checkpoint_every < 1:
            raise ValueError(f"checkpoint_every must be >= 1, got {self.checkpoint_every}")
        if self.seeds < 1 or self.devices < 0:
            raise ValueError(f"seeds must be >= 1 and devices >= 0, got seeds={self.seeds}, devices={self.devices}")
        if self.algo == "td3" and self.policy.squash is False:
            raise ValueError("policy.squash: TD3 needs a bounded (tanh) actor")
        if self.algo == "td3" and self.policy.squash is None:  # resolved, so config.json says what ran
            object.__setattr__(self, "policy", dataclasses.replace(self.policy, squash=True))

    @property
    def lanes(self) -> int:
        """Learners trained side by side, vmapped in one jit: the seeds, times the variants of a
        sweep (policy.frozen_sweep's sets or policy.topology_sweep's graphs)."""
        return self.seeds * len(self.policy.lanes)

    def lane(self, i: int) -> Config:
        """Lane i (sweep variant i // seeds, seed seed + i % seeds) as a run of one seed: its config.json."""
        policy = self.policy.lanes[i // self.seeds]
        return dataclasses.replace(self, seed=self.seed + i % self.seeds, seeds=1, policy=policy)

    @property
    def num_envs(self) -> int:
        """Environments per morphology (per device) of the chosen learner."""
        return self.ppo.num_envs if self.algo == "ppo" else self.td3.num_envs

    @property
    def learner(self):
        return self.ppo if self.algo == "ppo" else self.td3

    def to_json(self) -> str:
        return json.dumps(dataclasses.asdict(self), indent=2)

    @classmethod
    def from_json(cls, text: str) -> Config:
        return from_dict(cls, json.loads(text))


def from_dict(cls, data: dict):
    """A config from its saved dict. A field the dict lacks (saved before the field existed) takes
    what such runs ran with, where the class names it in SAVED_BEFORE, else its default."""
    hints = typing.get_type_hints(cls)
    before = getattr(cls, "SAVED_BEFORE", {})
    kwargs = {}
    for f in dataclasses.fields(cls):
        if f.name not in data:
            if f.name in before:
                kwargs[f.name] = before[f.name]
            continue
        value = data[f.name]
        if dataclasses.is_dataclass(hints[f.name]):
            value = from_dict(hints[f.name], value)
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[f.name] = value
    return cls(**kwargs)


_CENTIPEDE_PPO = PPOConfig(num_envs=64, rollout=32, minibatches=8)
_SMP_TD3 = TD3Config(num_envs=16)
PRESETS: dict[str, Config] = {
    "default": Config(),
    "snowflake-centipede20": Config(
        morphologies=("centipede_20",),
        total_steps=10_000_000,
        policy=PolicyConfig(kind="snowflake"),
        ppo=_CENTIPEDE_PPO,
    ),
    "nervenet-centipede20": Config(
        morphologies=("centipede_20",),
        total_steps=10_000_000,
        policy=PolicyConfig(kind="nervenet"),
        ppo=_CENTIPEDE_PPO,
    ),
    "mlp-centipede20": Config(
        morphologies=("centipede_20",), total_steps=10_000_000, policy=PolicyConfig(kind="mlp"), ppo=_CENTIPEDE_PPO
    ),
    # Chapter 6 (SMP benchmarks): TD3 with the SPEC §5 settings; 16 environments per morphology.
    "amorpheus-walker++": Config(
        morphologies=("walker++",),
        algo="td3",
        total_steps=10_000_000,
        policy=PolicyConfig(kind="transformer", topology="none"),
        td3=_SMP_TD3,
    ),
    "smp-walker++": Config(
        morphologies=("walker++",),
        algo="td3",
        total_steps=10_000_000,
        policy=PolicyConfig(kind="smp"),
        td3=_SMP_TD3,
    ),
}


def flags(cls, prefix: str = ""):
    """(flag, type, note) for every leaf field; the note is the field's trailing comment."""
    hints = typing.get_type_hints(cls)
    notes = _field_notes(cls)
    for f in dataclasses.fields(cls):
        kind = hints[f.name]
        if dataclasses.is_dataclass(kind):
            yield from flags(kind, f"{prefix}{f.name}.")
        else:
            yield prefix + f.name, kind, notes.get(f.name, "")


_SOURCE_LOCK = threading.Lock()  # inspect.getsource parses the module (ast), which is not thread-safe in CPython 3.11


@functools.cache
def _field_notes(cls) -> dict[str, str]:
    """The comment after each field of a dataclass's source, which is where the fields are documented.
    One thread at a time: parsers built in threads at once (experiments/run.py --parallel) failed
    with "SystemError: AST constructor recursion depth mismatch"."""
    with _SOURCE_LOCK:
        source = inspect.getsource(cls)
    found = re.finditer(r"^    (\w+): [^\n#]*#\s*(.+)$", source, flags=re.MULTILINE)
    return {m.group(1): m.group(2).strip() for m in found}


def _optional(kind):
    """T for a field typed `T | None`, else None."""
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        return next(k for k in typing.get_args(kind) if k is not type(None))
    return None


def _type_name(kind) -> str:
    origin = typing.get_origin(kind)
    if origin is tuple:
        return "list"
    inner = _optional(kind)
    if inner is not None:
        return f"{_type_name(inner)} or None"
    return {bool: "true/false"}.get(kind, getattr(kind, "__name__", str(kind)))


def _convert(kind, text: str):
    origin = typing.get_origin(kind)
    if origin is tuple:
        return tuple(x for x in text.split(",") if x)
    inner = _optional(kind)
    if inner is not None:
        if text.lower() == "none":
            return None
        kind = inner
    if kind is bool:
        if text.lower() not in ("true", "false", "1", "0"):
            raise argparse.ArgumentTypeError(f"expected true or false, got {text!r}")
        return text.lower() in ("true", "1")
    return kind(text)


def _replace(config, path: list[str], value):
    if len(path) == 1:
        return dataclasses.replace(config, **{path[0]: value})
    inner = getattr(config, path[0])
    return dataclasses.replace(config, **{path[0]: _replace(inner, path[1:], value)})


def parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        description=description,
        epilog="Flags after --preset change single fields of the preset; defaults shown are the 'default' preset's.",
    )
    p.add_argument(
        "--preset", default="default", choices=sorted(PRESETS), help="starting configuration (default: default)"
    )
    p.add_argument("--run-dir", default=None, help="where logs and checkpoints go (default runs/<preset>-<seed>)")
    p.add_argument("--resume", default=None, metavar="RUN_DIR", help="continue a stopped run from its checkpoint")
    p.add_argument("--max-updates", type=int, default=None, help="stop after this many updates in this process")
    p.add_argument(
        "--stop-at-steps",
        type=int,
        default=None,
        metavar="N",
        help="stop (with a checkpoint) once the run has taken N env steps in all, counted across resumes",
    )
    p.add_argument(
        "--log-every",
        type=int,
        default=1,
        metavar="N",
        help="one progress line, CSV row and TensorBoard point per N updates, each over those updates "
        "(for runs of tens of thousands of updates; a checkpoint also ends a row)",
    )
    for flag, kind, note in flags(Config):
        default = PRESETS["default"]
        for part in flag.split("."):
            default = getattr(default, part)
        listed = isinstance(default, tuple)
        shown = ",".join(default) if listed else default
        name = _type_name(kind)
        text = f"{note} ({name}{', comma-separated' if listed else ''}; default: {shown})".replace("%", "%%")
        metavar = name.split()[0].upper().replace("TRUE/FALSE", "BOOL")
        p.add_argument(f"--{flag}", type=str, default=None, metavar=metavar, help=text)
    return p


def _text(args: argparse.Namespace, flag: str) -> str | None:
    """What the command line gave for `flag` (argparse keeps the dots of nested flags)."""
    text = getattr(args, flag.replace(".", "_"), None)
    return vars(args).get(flag) if text is None else text


def given(args: argparse.Namespace) -> list[str]:
    """The config flags set on the command line (as `--flag`), --preset included."""
    named = [f"--{flag}" for flag, _, _ in flags(Config) if _text(args, flag) is not None]
    return (["--preset"] if args.preset != "default" else []) + named


def from_args(args: argparse.Namespace) -> Config:
    """The preset with every flag given on the command line applied; errors name the field."""
    config = PRESETS[args.preset]
    for flag, kind, _ in flags(Config):
        text = _text(args, flag)
        if text is None:
            continue
        try:
            value = _convert(kind, text)
        except (ValueError, argparse.ArgumentTypeError) as err:
            raise ValueError(f"--{flag}: {err}") from None
        config = _replace(config, flag.split("."), value)
    return config
