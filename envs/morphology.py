"""A robot as the policy sees it: host-side facts about its nodes, read once from its MJCF.

Nodes are the root body plus one node per actuated joint, in kinematic pre-order (a body's joints
in their XML order). For the SMP families, whose limbs carry one hinge each, this is one node per
body; for the centipede it is NerveNet's graph. The parent of a joint node is the joint before it
in the same body, else the first actuated joint of the nearest ancestor body that has one, else
the root; this reproduces NerveNet's centipede edges (body_k - bodyupdown_k, body_k - hips of
torso_k, body_k - body_k+1).
"""

from __future__ import annotations

import dataclasses
import pathlib

import mujoco
import numpy as np

import morphologies
from amorph import graph
from envs.families import FAMILIES, node_type

_J = mujoco.mjtJoint
SUPPORTED_ROOT_JOINTS = (int(_J.mjJNT_FREE), int(_J.mjJNT_SLIDE), int(_J.mjJNT_HINGE))
SUPPORTED_LIMB_JOINTS = (int(_J.mjJNT_HINGE), int(_J.mjJNT_SLIDE))

# One vocabulary of node types for every family, so mixed batches share a type embedding.
NODE_TYPES = (
    "root",
    "thigh",
    "shin",
    "foot",
    "shoulder",
    "elbow",
    "hip",
    "ankle",
    "body",
    "bodyupdown",
    "joint",
)


class MorphologyError(ValueError):
    """An XML that MuJoCo cannot load or that amorph cannot turn into a node graph."""


@dataclasses.dataclass(frozen=True, eq=False)
class Morphology:
    """Static description of one robot; arrays are indexed by node (length num_nodes)."""

    name: str
    path: pathlib.Path
    family: str  # key of envs.families.FAMILIES
    mj_model: mujoco.MjModel
    node_names: tuple[str, ...]  # "root body name" then joint names
    node_body: np.ndarray  # int32 body id whose kinematics a node reports
    node_joint: np.ndarray  # int32 joint id, -1 for the root
    node_actuator: np.ndarray  # int32 actuator id, -1 for the root
    parents: np.ndarray  # int32, -1 for the root
    node_types: np.ndarray  # int32 index into NODE_TYPES
    root_body: int
    healthy_z: tuple[float, float] | None  # declared bounds on the root height, if any

    @property
    def num_nodes(self) -> int:
        return len(self.node_names)

    @property
    def num_actuators(self) -> int:
        return int(self.mj_model.nu)

    @property
    def actuator_node(self) -> np.ndarray:
        """[nu] int32: the node that drives each actuator."""
        out = np.zeros(self.num_actuators, dtype=np.int32)
        real = self.node_actuator >= 0
        out[self.node_actuator[real]] = np.nonzero(real)[0]
        return out

    def edges(self, topology: str = "morphology") -> np.ndarray:
        """[2, E] (senders, receivers) of this robot's graph under `topology` (amorph.graph)."""
        return graph.edges(self.parents, topology)

    def tree_parents(self, topology: str = "morphology") -> np.ndarray:
        return graph.tree_parents(self.parents, topology)


def load(name_or_path: str | pathlib.Path) -> Morphology:
    """A registered morphology by name, or any MJCF file by path."""
    text = str(name_or_path)
    if text.endswith(".xml") or pathlib.Path(text).exists():
        path = pathlib.Path(text)
        if not path.is_file():
            raise FileNotFoundError(f"no such XML file: {path}")
        name = path.stem
    else:
        path = morphologies.path(text)
        name = text
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as err:
        raise MorphologyError(f"{path}: MuJoCo cannot load this XML: {err}") from None
    return from_model(model, name, path)


def _custom_text(model: mujoco.MjModel, key: str) -> str | None:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TEXT, key)
    if i < 0:
        return None
    start = model.text_adr[i]
    return bytes(model.text_data[start : start + model.text_size[i] - 1]).decode()


def _custom_numeric(model: mujoco.MjModel, key: str) -> np.ndarray | None:
    i = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, key)
    if i < 0:
        return None
    start = model.numeric_adr[i]
    return np.asarray(model.numeric_data[start : start + model.numeric_size[i]], dtype=np.float64)


def _root_body(model: mujoco.MjModel, path) -> int:
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0 and _subtree_has_joint(model, b)]
    if len(roots) != 1:
        raise MorphologyError(f"{path}: expected exactly one moving body tree under <worldbody>, found {len(roots)}")
    return roots[0]


def _subtree_has_joint(model: mujoco.MjModel, body: int) -> bool:
    return any(model.body_jntnum[b] > 0 for b in range(model.nbody) if _is_descendant(model, b, body))


def _is_descendant(model, b: int, ancestor: int) -> bool:
    while b > 0:
        if b == ancestor:
            return True
        b = model.body_parentid[b]
    return False


def _joint_actuators(model: mujoco.MjModel, path) -> dict[int, int]:
    if model.nu == 0:
        raise MorphologyError(f"{path}: the model has no actuators; amorph needs one motor per node")
    out: dict[int, int] = {}
    for a in range(model.nu):
        if int(model.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT):
            raise MorphologyError(f"{path}: actuator {model.actuator(a).name!r} does not drive a joint directly")
        joint = int(model.actuator_trnid[a, 0])
        if joint in out:
            raise MorphologyError(f"{path}: joint {model.joint(joint).name!r} has more than one actuator")
        out[joint] = a
    return out


def from_model(model: mujoco.MjModel, name: str, path: pathlib.Path) -> Morphology:
    """Read the node graph of `model`; raises MorphologyError naming what is unsupported."""
    root = _root_body(model, path)
    for j in range(model.njnt):
        kind = int(model.jnt_type[j])
        allowed = SUPPORTED_ROOT_JOINTS if model.jnt_bodyid[j] == root else SUPPORTED_LIMB_JOINTS
        if kind not in allowed:
            kind_name = mujoco.mjtJoint(kind).name.removeprefix("mjJNT_").lower()
            raise MorphologyError(
                f"{path}: joint {model.joint(j).name!r} has unsupported type {kind_name!r} "
                f"(limbs may use hinge or slide joints; the root may also be free)"
            )
    actuated = _joint_actuators(model, path)
    for joint in actuated:
        if model.jnt_bodyid[joint] == root:
            raise MorphologyError(f"{path}: actuated joint {model.joint(joint).name!r} is on the root body")
    family = _custom_text(model, "amorph_family") or "generic"
    if family not in FAMILIES:
        raise MorphologyError(f"{path}: unknown amorph_family {family!r}; known: {', '.join(FAMILIES)}")

    names, bodies, joints, acts, parents = [model.body(root).name], [root], [-1], [-1], [-1]
    first_node_of_body = {root: 0}
    for b in range(root + 1, model.nbody):
        if not _is_descendant(model, b, root):
            continue
        ancestor = model.body_parentid[b]
        while ancestor not in first_node_of_body:
            ancestor = model.body_parentid[ancestor]
        parent = first_node_of_body[ancestor]
        for j in range(model.body_jntadr[b], model.body_jntadr[b] + model.body_jntnum[b]):
            if j not in actuated:
                continue
            if b not in first_node_of_body:
                first_node_of_body[b] = len(names)
            names.append(model.joint(j).name)
            bodies.append(b)
            joints.append(j)
            acts.append(actuated[j])
            parents.append(parent)
            parent = len(names) - 1
    types = [node_type(family, model.body(bodies[i]).name, names[i], i == 0) for i in range(len(names))]
    healthy = _custom_numeric(model, "amorph_healthy_z")
    if healthy is not None:
        healthy = (float(healthy[0]), float(healthy[1]) if len(healthy) > 1 else float("inf"))
    return Morphology(
        name=name,
        path=pathlib.Path(path),
        family=family,
        mj_model=model,
        node_names=tuple(names),
        node_body=np.asarray(bodies, np.int32),
        node_joint=np.asarray(joints, np.int32),
        node_actuator=np.asarray(acts, np.int32),
        parents=np.asarray(parents, np.int32),
        node_types=np.asarray([NODE_TYPES.index(t) for t in types], np.int32),
        root_body=root,
        healthy_z=healthy,
    )
