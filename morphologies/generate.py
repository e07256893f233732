"""Write every registered robot as MJCF, in local coordinates, from the facts of the model tables.

Each family is a table of limbs (body, parent, position, geoms, joint, motor gear); a variant is
the full table with some limbs (and so their subtrees) left out. Every body that remains keeps the
position it has in the full model. Run `python -m morphologies.generate` to rewrite the files;
`tests/test_morphologies.py` checks that doing so reproduces the committed files byte for byte.
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
import xml.etree.ElementTree as ET

XML_DIR = pathlib.Path(__file__).parent / "xml"

CENTIPEDE_SIZES = (3, 4, 5, 6, 7, 8, 10, 12, 14, 18, 20, 24, 30, 40, 50)


@dataclasses.dataclass(frozen=True)
class Geom:
    type: str  # capsule | sphere
    size: tuple[float, ...]  # capsule: radius (fromto gives the length); sphere: radius
    fromto: tuple[float, ...] | None = None  # capsule end points in the body frame
    pos: tuple[float, ...] | None = None
    axisangle: tuple[float, ...] | None = None  # orientation, in the model's angle unit
    friction: tuple[float, ...] | None = None  # None: the family default
    density: float | None = None


@dataclasses.dataclass(frozen=True)
class Joint:
    name: str
    axis: tuple[float, float, float]
    range: tuple[float, float]  # in the model's angle unit
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    stiffness: float | None = None
    damping: float | None = None
    armature: float | None = None


@dataclasses.dataclass(frozen=True)
class Limb:
    """One body below the root, with its single actuated hinge."""

    name: str
    parent: str
    pos: tuple[float, float, float]
    geoms: tuple[Geom, ...]
    joint: Joint
    gear: float


@dataclasses.dataclass(frozen=True)
class PlanarRobot:
    """A planar robot of the SMP families: a root body with slide x, slide z, hinge y."""

    family: str
    root_names: tuple[str, str, str]  # slide x, slide z, hinge y
    root_pos: tuple[float, float, float]
    root_geoms: tuple[Geom, ...]
    rootz_ref: float
    rooty_pos: tuple[float, float, float]
    limbs: tuple[Limb, ...]
    timestep: float
    integrator: str
    angle: str  # degree | radian
    joint_default: dict[str, str]
    geom_default: dict[str, str]
    floor: dict[str, str]
    root_armature: float = 0.0


def _fmt(values) -> str:
    if isinstance(values, (int, float)):
        values = (values,)
    return " ".join(_num(v) for v in values)


def _num(v: float) -> str:
    text = f"{v:.6g}"
    return "0" if text == "-0" else text


def _root_element(model: str, family: str, angle: str, timestep: float, integrator: str, healthy_z=None):
    """The <mujoco> element; `amorph_family` and `amorph_healthy_z` tell envs/ how to run it."""
    root = ET.Element("mujoco", model=model)
    ET.SubElement(root, "compiler", angle=angle, inertiafromgeom="true", autolimits="true")
    ET.SubElement(root, "option", timestep=_num(timestep), integrator=integrator)
    custom = ET.SubElement(root, "custom")
    ET.SubElement(custom, "text", name="amorph_family", data=family)
    if healthy_z is not None:
        ET.SubElement(custom, "numeric", name="amorph_healthy_z", data=_fmt(healthy_z))
    asset = ET.SubElement(root, "asset")
    ET.SubElement(
        asset,
        "texture",
        name="grid",
        type="2d",
        builtin="checker",
        width="256",
        height="256",
        rgb1=".2 .3 .4",
        rgb2=".1 .15 .2",
    )
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="20 20", reflectance=".1")
    return root


def _defaults(root, joint: dict[str, str], geom: dict[str, str]):
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "joint", **joint)
    ET.SubElement(default, "geom", **geom)
    ET.SubElement(default, "motor", ctrlrange="-1 1")


def _worldbody(root, floor: dict[str, str]):
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", name="sun", pos="0 0 4", dir="0 0 -1", directional="true")
    ET.SubElement(
        world,
        "geom",
        name="floor",
        type="plane",
        size="50 50 0.1",
        material="grid",
        contype="1",
        conaffinity="1",
        **floor,
    )
    return world


def _geom(parent, geom: Geom, name: str):
    attrs = {"name": name, "type": geom.type, "size": _fmt(geom.size)}
    for key in ("fromto", "pos", "axisangle", "friction"):
        if getattr(geom, key) is not None:
            attrs[key] = _fmt(getattr(geom, key))
    if geom.density is not None:
        attrs["density"] = _num(geom.density)
    ET.SubElement(parent, "geom", **attrs)


def _joint(parent, joint: Joint):
    attrs = {
        "name": joint.name,
        "type": "hinge",
        "axis": _fmt(joint.axis),
        "pos": _fmt(joint.pos),
        "range": _fmt(joint.range),
    }
    for key in ("stiffness", "damping", "armature"):
        if getattr(joint, key) is not None:
            attrs[key] = _num(getattr(joint, key))
    ET.SubElement(parent, "joint", **attrs)


def _to_text(root) -> str:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def planar_xml(robot: PlanarRobot, model: str, keep: set[str], healthy_z=None) -> str:
    """MJCF of `robot` with only the limbs named in `keep` (their parents must be kept too).

    healthy_z: (low, high) or (low,) bounds on the root height qpos[1] outside which an episode
    terminates; None for a robot that never terminates.
    """
    root = _root_element(model, robot.family, robot.angle, robot.timestep, robot.integrator, healthy_z)
    _defaults(root, robot.joint_default, robot.geom_default)
    world = _worldbody(root, robot.floor)
    sx, sz, hy = robot.root_names
    torso = ET.SubElement(world, "body", name="torso", pos=_fmt(robot.root_pos))
    slide_pos = _fmt((0.0, 0.0, -robot.root_pos[2]))
    arm = _num(robot.root_armature)
    common = {"limited": "false", "stiffness": "0", "damping": "0", "armature": arm}
    ET.SubElement(torso, "joint", name=sx, type="slide", axis="1 0 0", pos=slide_pos, **common)
    ET.SubElement(
        torso,
        "joint",
        name=sz,
        type="slide",
        axis="0 0 1",
        pos=slide_pos,
        ref=_num(robot.rootz_ref),
        **common,
    )
    ET.SubElement(torso, "joint", name=hy, type="hinge", axis="0 1 0", pos=_fmt(robot.rooty_pos), **common)
    for i, geom in enumerate(robot.root_geoms):
        _geom(torso, geom, "torso" if i == 0 else f"torso_{i}")
    bodies = {"torso": torso}
    actuators = ET.Element("actuator")
    for limb in robot.limbs:
        if limb.name not in keep:
            continue
        if limb.parent not in bodies:
            raise ValueError(f"{model}: limb {limb.name!r} kept without its parent {limb.parent!r}")
        body = ET.SubElement(bodies[limb.parent], "body", name=limb.name, pos=_fmt(limb.pos))
        _joint(body, limb.joint)
        for i, geom in enumerate(limb.geoms):
            _geom(body, geom, limb.name if i == 0 else f"{limb.name}_{i}")
        bodies[limb.name] = body
        ET.SubElement(actuators, "motor", name=limb.joint.name, joint=limb.joint.name, gear=_num(limb.gear))
    root.append(actuators)
    return _to_text(root)


# ----------------------------------------------------------------------------------- walker
def _walker() -> PlanarRobot:
    def limb(name, parent, z_top, z_bottom, radius):
        geom = Geom("capsule", (radius,), fromto=(0, 0, 0, 0, 0, z_bottom - z_top))
        pos = (0.0, 0.0, z_top - (1.6 if parent == "torso" else _WALKER_TOPS[parent]))
        return Limb(name, parent, pos, (geom,), Joint(f"{name}_joint", (0, -1, 0), (-75, 75)), 100)

    def foot(name, parent):
        geom = Geom("capsule", (0.06,), fromto=(0, 0, 0, 0.2, 0, 0))
        return Limb(name, parent, (0, 0, -0.384), (geom,), Joint(f"{name}_joint", (0, -1, 0), (-75, 75)), 100)

    limbs = []
    for side in ("left", "right"):
        limbs += [
            limb(f"{side}1", "torso", 1.0, 0.52, 0.056),
            limb(f"{side}2", f"{side}1", 0.52, 0.136, 0.0448),
            foot(f"{side}3", f"{side}2"),
        ]
    return PlanarRobot(
        family="walker",
        root_names=("rootx", "rootz", "rooty"),
        root_pos=(0, 0, 1.6),
        root_geoms=(Geom("capsule", (0.07,), fromto=(0, 0, 0, 0, 0, -0.6)),),
        rootz_ref=1.25,
        rooty_pos=(0, 0, -0.35),
        limbs=tuple(limbs),
        timestep=0.002,
        integrator="RK4",
        angle="degree",
        joint_default={"damping": "0.1", "armature": "0.01"},
        geom_default={
            "density": "1000",
            "friction": "0.9 0.1 0.1",
            "contype": "1",
            "conaffinity": "0",
            "condim": "3",
        },
        floor={"friction": "0.7 0.1 0.1", "condim": "3"},
    )


_WALKER_TOPS = {"left1": 1.0, "right1": 1.0, "left2": 0.52, "right2": 0.52}
# Limbs added one at a time, walker_2 .. walker_7 (SMP's "main" variants).
WALKER_ORDER = ("left1", "right1", "left2", "right2", "left3", "right3")


# ----------------------------------------------------------------------------------- hopper
def _hopper(size: int) -> PlanarRobot:
    hinge = {"range": (-150, 0)}
    torso_z = 1.75 if size == 5 else 1.25
    thigh = Limb(
        "thigh",
        "torso",
        (0, 0, -0.2),
        (Geom("capsule", (0.05,), fromto=(0, 0, 0, 0, 0, -0.45)),),
        Joint("thigh_joint", (0, -1, 0), **hinge),
        200,
    )
    segment = Geom("capsule", (0.04,), fromto=(0, 0, 0.25, 0, 0, -0.25))
    leg = Limb("leg", "thigh", (0, 0, -0.7), (segment,), Joint("leg_joint", (0, -1, 0), pos=(0, 0, 0.25), **hinge), 200)
    lower = Limb(
        "lower_leg",
        "leg",
        (0, 0, -0.5),
        (segment,),
        Joint("lower_leg_joint", (0, -1, 0), pos=(0, 0, 0.25), **hinge),
        200,
    )
    chain = {3: [thigh], 4: [thigh, leg], 5: [thigh, leg, lower]}[size]
    foot_pos = {3: (0.13, 0, -1.05), 4: (0.13, 0, -0.35), 5: (0.13, 0, -0.35)}[size]
    foot = Limb(
        "foot",
        chain[-1].name,
        foot_pos,
        (Geom("capsule", (0.06,), fromto=(-0.26, 0, 0.1, 0.13, 0, 0.1), friction=(2.0, 0.005, 0.0001)),),
        Joint("foot_joint", (0, -1, 0), (-45, 45), pos=(-0.13, 0, 0.1)),
        200,
    )
    return PlanarRobot(
        family="hopper",
        root_names=("rootx", "rootz", "rooty"),
        root_pos=(0, 0, torso_z),
        root_geoms=(Geom("capsule", (0.05,), fromto=(0, 0, 0.2, 0, 0, -0.2)),),
        rootz_ref=torso_z,
        rooty_pos=(0, 0, 0),
        limbs=(*chain, foot),
        timestep=0.002,
        integrator="RK4",
        angle="degree",
        joint_default={"damping": "1", "armature": "1"},
        geom_default={
            "density": "1000",
            "friction": "0.9 0.005 0.0001",
            "contype": "1",
            "conaffinity": "1",
            "condim": "1",
            "margin": "0.001",
        },
        floor={"friction": "1 0.005 0.0001", "condim": "3"},
    )


HOPPER_MIN_Z = {3: 0.45, 4: 0.6, 5: 0.95}


# -------------------------------------------------------------------------------- humanoid
def _humanoid() -> PlanarRobot:
    def cap(radius, *fromto):
        return Geom("capsule", (radius,), fromto=fromto)

    def sphere(radius, *pos):
        return Geom("sphere", (radius,), pos=pos)

    def joint(name, axis, rng, stiffness, damping, armature, pos=(0, 0, 0)):
        return Joint(name, axis, rng, pos=pos, stiffness=stiffness, damping=damping, armature=armature)

    limbs = []
    for side, s in (("right", -1), ("left", 1)):
        limbs += [
            Limb(
                f"{side}_thigh",
                "torso",
                (0, 0.1 * s, -0.465),
                (cap(0.06, 0, 0, 0, 0, -0.01 * s, -0.34),),
                joint(f"{side}_hip_y", (0, 1, 0), (-110, 20), 20, 5, 0.008 if side == "right" else 0.01),
                150,
            ),
            Limb(
                f"{side}_shin",
                f"{side}_thigh",
                (0, -0.01 * s, -0.403),
                (cap(0.049, 0, 0, 0, 0, 0, -0.3), sphere(0.075, 0, 0, -0.35)),
                joint(f"{side}_knee", (0, -1, 0), (-160, -2), 0 if side == "right" else 1, 1, 0.006, pos=(0, 0, 0.02)),
                100,
            ),
        ]
    for side, s in (("right", -1), ("left", 1)):
        shoulder = (-85, 60) if side == "right" else (-60, 85)
        limbs += [
            Limb(
                f"{side}_upper_arm",
                "torso",
                (0, 0.17 * s, 0.06),
                (cap(0.04, 0, 0, 0, 0.16, 0.16 * s, -0.16),),
                joint(f"{side}_shoulder1", (0, -1, 0), shoulder, 1, 1, 0.006),
                12.5,
            ),
            Limb(
                f"{side}_lower_arm",
                f"{side}_upper_arm",
                (0.18, 0.18 * s, -0.18),
                (cap(0.031, 0.01, 0.01 * -s, 0.01, 0.17, 0.17 * -s, 0.17), sphere(0.04, 0.18, 0.18 * -s, 0.18)),
                joint(f"{side}_elbow", (0, -1, 0), (-90, 50), 0, 1, 0.0028),
                12.5,
            ),
        ]
    torso = (
        cap(0.07, 0, -0.07, 0, 0, 0.07, 0),
        sphere(0.09, 0, 0, 0.19),
        cap(0.06, -0.01, -0.06, -0.12, -0.01, 0.06, -0.12),
        cap(0.06, -0.01, -0.06, -0.26, -0.01, 0.06, -0.26),
        cap(0.09, -0.02, -0.07, -0.425, -0.02, 0.07, -0.425),
    )
    return PlanarRobot(
        family="humanoid",
        root_names=("abdomen_x", "abdomen_z", "abdomen_y"),
        root_pos=(0, 0, 1.4),
        root_geoms=torso,
        rootz_ref=1.25,
        rooty_pos=(0, 0, 1.1),
        limbs=tuple(limbs),
        timestep=0.002,
        integrator="RK4",
        angle="degree",
        joint_default={},
        geom_default={
            "density": "1000",
            "friction": "0.7 0.1 0.1",
            "contype": "1",
            "conaffinity": "0",
            "condim": "3",
        },
        floor={"friction": "0.7 0.1 0.1", "condim": "3"},
        root_armature=0.02,
    )


HUMANOID_VARIANTS = {
    "humanoid_2d_9_full": (),
    "humanoid_2d_7_left_arm": ("left_upper_arm", "left_lower_arm"),
    "humanoid_2d_7_right_arm": ("right_upper_arm", "right_lower_arm"),
    "humanoid_2d_7_left_leg": ("left_thigh", "left_shin"),
    "humanoid_2d_7_right_leg": ("right_thigh", "right_shin"),
    "humanoid_2d_7_lower_arms": ("left_lower_arm", "right_lower_arm"),
    "humanoid_2d_8_left_knee": ("left_shin",),
    "humanoid_2d_8_right_knee": ("right_shin",),
}


# --------------------------------------------------------------------------------- cheetah
def _cheetah() -> PlanarRobot:
    def limb(name, parent, pos, geom_pos, angle, half, rng, stiffness, damping, gear):
        geom = Geom("capsule", (0.046, half), pos=geom_pos, axisangle=(0, 1, 0, angle))
        joint = Joint(name, (0, 1, 0), rng, stiffness=stiffness, damping=damping)
        return Limb(name, parent, pos, (geom,), joint, gear)

    limbs = (
        limb("bthigh", "torso", (-0.5, 0, 0), (0.1, 0, -0.13), -3.8, 0.145, (-0.52, 1.05), 240, 6, 120),
        limb("bshin", "bthigh", (0.16, 0, -0.25), (-0.14, 0, -0.07), -2.03, 0.15, (-0.785, 0.785), 180, 4.5, 90),
        limb("bfoot", "bshin", (-0.28, 0, -0.14), (0.03, 0, -0.097), -0.27, 0.094, (-0.4, 0.785), 120, 3, 60),
        limb("fthigh", "torso", (0.5, 0, 0), (-0.07, 0, -0.12), 0.52, 0.133, (-1, 0.7), 180, 4.5, 120),
        limb("fshin", "fthigh", (-0.14, 0, -0.24), (0.065, 0, -0.09), -0.6, 0.106, (-1.2, 0.87), 120, 3, 60),
        limb("ffoot", "fshin", (0.13, 0, -0.18), (0.045, 0, -0.07), -0.6, 0.07, (-0.5, 0.5), 60, 1.5, 30),
    )
    torso = (
        Geom("capsule", (0.046,), fromto=(-0.5, 0, 0, 0.5, 0, 0)),
        Geom("capsule", (0.046, 0.15), pos=(0.6, 0, 0.1), axisangle=(0, 1, 0, 0.87)),
    )
    return PlanarRobot(
        family="cheetah",
        root_names=("rootx", "rootz", "rooty"),
        root_pos=(0, 0, 0.7),
        root_geoms=torso,
        rootz_ref=0.0,
        rooty_pos=(0, 0, 0),
        limbs=limbs,
        timestep=0.01,
        integrator="Euler",
        angle="radian",
        joint_default={"armature": "0.1"},
        geom_default={
            "density": "1000",
            "friction": "0.4 0.1 0.1",
            "contype": "1",
            "conaffinity": "0",
            "condim": "3",
        },
        floor={"friction": "0.4 0.1 0.1", "condim": "3"},
    )


CHEETAH_VARIANTS = {
    "cheetah_2_back": ("bthigh",),
    "cheetah_2_front": ("fthigh",),
    "cheetah_3_back": ("bthigh", "bshin"),
    "cheetah_3_front": ("fthigh", "fshin"),
    "cheetah_3_balanced": ("bthigh", "fthigh"),
    "cheetah_4_allback": ("bthigh", "bshin", "bfoot"),
    "cheetah_4_allfront": ("fthigh", "fshin", "ffoot"),
    "cheetah_4_back": ("bthigh", "bshin", "fthigh"),
    "cheetah_4_front": ("bthigh", "fthigh", "fshin"),
    "cheetah_5_back": ("bthigh", "bshin", "bfoot", "fthigh"),
    "cheetah_5_front": ("bthigh", "fthigh", "fshin", "ffoot"),
    "cheetah_5_balanced": ("bthigh", "bshin", "fthigh", "fshin"),
    "cheetah_6_back": ("bthigh", "bshin", "bfoot", "fthigh", "fshin"),
    "cheetah_6_front": ("bthigh", "bshin", "fthigh", "fshin", "ffoot"),
    "cheetah_7_full": ("bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot"),
}


# ------------------------------------------------------------------------------- centipede
def centipede_xml(n: int) -> str:
    """Centipede-n: n legs on ceil(n/2) torsos; an odd n leaves the last torso one (left) leg."""
    if n < 2:
        raise ValueError(f"a centipede needs at least 2 legs, got {n}")
    root = _root_element(f"centipede_{n}", "centipede", "degree", 0.01, "RK4")
    _defaults(
        root,
        {"limited": "true", "armature": "1", "damping": "1"},
        {
            "density": "25",
            "friction": "1.5 0.1 0.1",
            "contype": "1",
            "conaffinity": "0",
            "condim": "3",
            "margin": "0.01",
        },
    )
    world = _worldbody(root, {"friction": "1.5 0.1 0.1", "condim": "3"})
    motors: list[tuple[str, float]] = []
    parent = world
    for k in range(math.ceil(n / 2)):
        torso = ET.SubElement(parent, "body", name=f"torso_{k}", pos="0 0 0.75" if k == 0 else "0.5 0 0")
        if k == 0:
            ET.SubElement(torso, "joint", name="root", type="free", limited="false", armature="0", damping="0")
        else:
            ET.SubElement(torso, "joint", name=f"body_{k}", type="hinge", axis="0 0 1", pos="-0.25 0 0", range="-20 20")
            ET.SubElement(
                torso, "joint", name=f"bodyupdown_{k}", type="hinge", axis="0 1 0", pos="-0.25 0 0", range="-10 30"
            )
        ET.SubElement(torso, "geom", name=f"torso_{k}", type="sphere", size="0.25", density="100")
        for i in (2 * k, 2 * k + 1):
            if i >= n:
                break
            side = -1.0 if i % 2 == 0 else 1.0
            hip = f"{'left' if i % 2 == 0 else 'right'}hip_{i}"
            leg = ET.SubElement(torso, "body", name=f"legbody_{i}", pos=_fmt((0, 0.28 * side, 0)))
            ET.SubElement(leg, "joint", name=hip, type="hinge", axis="0 0 1", range="-40 40")
            ET.SubElement(
                leg, "geom", name=f"legGeom_{i}", type="capsule", size="0.08", fromto=_fmt((0, 0, 0, 0, 0.28 * side, 0))
            )
            foot = ET.SubElement(leg, "body", name=f"frontFoot_{i}", pos=_fmt((0, 0.28 * side, 0)))
            ET.SubElement(foot, "joint", name=f"ankle_{i}", type="hinge", axis=_fmt((-side, 0, 0)), range="30 100")
            ET.SubElement(
                foot,
                "geom",
                name=f"footGeom_{i}",
                type="capsule",
                size="0.08",
                fromto=_fmt((0, 0, 0, 0, 0.6 * side, 0)),
            )
            motors += [(hip, 150), (f"ankle_{i}", 150)]
            if i % 2 == 1 and i > 1:
                motors += [(f"body_{k}", 100), (f"bodyupdown_{k}", 100)]
        parent = torso
    actuators = ET.SubElement(root, "actuator")
    for joint, gear in motors:
        ET.SubElement(actuators, "motor", name=joint, joint=joint, gear=_num(gear))
    return _to_text(root)


# ---------------------------------------------------------------------------------- all
def all_models() -> dict[str, tuple[str, str]]:
    """name -> (family folder, MJCF text) for every registered morphology."""
    models: dict[str, tuple[str, str]] = {}
    for n in CENTIPEDE_SIZES:
        models[f"centipede_{n}"] = ("centipede", centipede_xml(n))
    walker = _walker()
    for k in range(2, 8):
        name = f"walker_{k}_main"
        healthy = (0.54, 1.74) if k <= 3 else (0.664, 1.864) if k == 4 else (0.8, 2.0)
        models[name] = ("walker", planar_xml(walker, name, set(WALKER_ORDER[: k - 1]), healthy))
    for size in (3, 4, 5):
        robot = _hopper(size)
        keep = {limb.name for limb in robot.limbs}
        models[f"hopper_{size}"] = ("hopper", planar_xml(robot, f"hopper_{size}", keep, (HOPPER_MIN_Z[size],)))
    humanoid = _humanoid()
    for name, missing in HUMANOID_VARIANTS.items():
        keep = {limb.name for limb in humanoid.limbs} - set(missing)
        models[name] = ("humanoid", planar_xml(humanoid, name, keep, (0.4, 2.1)))
    cheetah = _cheetah()
    for name, keep in CHEETAH_VARIANTS.items():
        models[name] = ("cheetah", planar_xml(cheetah, name, set(keep)))
    return models


def main() -> None:
    for name, (folder, text) in all_models().items():
        path = XML_DIR / folder / f"{name}.xml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    print(f"wrote {len(all_models())} models under {XML_DIR}")


if __name__ == "__main__":
    main()
