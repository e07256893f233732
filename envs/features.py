"""Node features: what each node of the padded graph observes. Documented once, here.

Three schemes; `envs.make(features="auto")` takes each family's default when all morphologies of a
batch share it, and `general` otherwise. All positions and velocities are in the world frame, read
from kinematics recomputed at the end of every control step. Angles of joint ranges are in degrees.

`smp` (19, the SMP/Amorpheus limb observation; one node per limb):
   0-2   body position; x relative to the root body's x (see smp_compat)
   3-5   body linear velocity, clipped to [-10, 10]
   6-8   body angular velocity
   9-11  body orientation as an exponential map (axis * angle of xquat)
  12-15  limb-type one-hot (families.SMP_ONE_HOT; zero for an unlisted type)
  16     joint angle (q - lo) / (hi - lo); 0 on the root
  17-18  joint range ((180 + lo) / 360, (180 + hi) / 360); (0, 0) on the root
  smp_compat=True reproduces the original's two quirks: (a) the root's own x is subtracted in
  place, so the root reports x = 0, a linear velocity shifted by cross(w, (-x_root, 0, 0)), and
  every other limb its absolute x; (b) humanoid limb types never match, so the one-hot is zero.

`nervenet` (17, NerveNet's centipede graph; joint nodes use the first 8, the rest are zero):
  root   0 height z; 1-4 orientation quaternion (w, x, y, z); 5-10 linear then angular velocity
         (qvel of a free root: world linear, local angular; otherwise the body's world
         velocities); 11-16 cfrc_ext of the root body clipped to [-1, 1]
  joint  0 joint position; 1 joint velocity; 2-7 cfrc_ext of the joint's body clipped to [-1, 1]

`general` (17, for any XML and for mixed batches; one node per actuated joint, plus the root):
   0-1   body position x, y relative to the root body
   2     body height z
   3-5   body linear velocity, clipped to [-10, 10]
   6-8   body angular velocity, clipped to [-10, 10]
   9-11  body orientation as an exponential map
  12     joint position normalised by its range, (q - lo) / (hi - lo); 0 on the root
  13-14  joint range, hinge in degrees as in smp (slides: lo, hi in metres); (0, 0) on the root
  15     joint velocity, clipped to [-10, 10]; 0 on the root
  16     1 on the root, 0 elsewhere
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

from envs.families import SMP_ONE_HOT, cfrc_ext
from envs.morphology import NODE_TYPES, Morphology

SCHEMES = {"smp": 19, "nervenet": 17, "general": 17}


@dataclasses.dataclass(frozen=True)
class NodeIndex:
    """Per-node index arrays of one morphology (numpy, static under jit)."""

    body: np.ndarray  # [n] body id
    qpos: np.ndarray  # [n] qpos address of the node's joint (0 on the root, masked)
    dof: np.ndarray  # [n] dof address of the node's joint (0 on the root, masked)
    is_root: np.ndarray  # [n] bool
    is_hinge: np.ndarray  # [n] bool
    lo: np.ndarray  # [n] joint range low (radians for hinges), 0 on the root
    hi: np.ndarray  # [n] joint range high, 0 on the root
    one_hot: np.ndarray  # [n, 4] SMP limb type (corrected)
    root_body: int
    free_root: bool
    family: str

    @classmethod
    def build(cls, morph: Morphology) -> NodeIndex:
        m = morph.mj_model
        joint = np.maximum(morph.node_joint, 0)
        is_root = morph.node_joint < 0
        limited = m.jnt_limited[joint].astype(bool) & ~is_root
        lo = np.where(limited, m.jnt_range[joint, 0], 0.0)
        hi = np.where(limited, m.jnt_range[joint, 1], 0.0)
        slots = SMP_ONE_HOT.get(morph.family, ())
        one_hot = np.zeros((morph.num_nodes, 4), np.float32)
        for i, t in enumerate(morph.node_types):
            if NODE_TYPES[t] in slots:
                one_hot[i, slots.index(NODE_TYPES[t])] = 1.0
        root_joint = m.body_jntadr[morph.root_body]
        return cls(
            body=morph.node_body,
            qpos=np.where(is_root, 0, m.jnt_qposadr[joint]),
            dof=np.where(is_root, 0, m.jnt_dofadr[joint]),
            is_root=is_root,
            is_hinge=(m.jnt_type[joint] == mujoco.mjtJoint.mjJNT_HINGE) & ~is_root,
            lo=lo.astype(np.float32),
            hi=hi.astype(np.float32),
            one_hot=one_hot,
            root_body=morph.root_body,
            free_root=bool(m.jnt_type[root_joint] == mujoco.mjtJoint.mjJNT_FREE),
            family=morph.family,
        )


def body_linvel(d: mjx.Data, bodies, root_of_body) -> jax.Array:
    """[len(bodies), 3] world linear velocity of each body's frame origin.

    cvel holds (angular, linear) at the subtree centre of mass of the body's kinematic root.
    """
    ang, lin = d.cvel[bodies, :3], d.cvel[bodies, 3:]
    offset = d.xpos[bodies] - d.subtree_com[root_of_body[bodies]]
    return lin + jnp.cross(ang, offset)


def quat_to_expmap(q: jax.Array) -> jax.Array:
    """[..., 4] unit quaternions (w, x, y, z) -> [..., 3] axis * angle, angle in [0, pi]."""
    q = jnp.where(q[..., :1] < 0, -q, q)
    w, v = q[..., 0], q[..., 1:]
    s = jnp.linalg.norm(v, axis=-1)
    safe_s = jnp.where(s > 1e-8, s, 1.0)
    scale = jnp.where(s > 1e-8, 2.0 * jnp.arctan2(s, w) / safe_s, 2.0 / jnp.maximum(w, 1e-8))
    return v * scale[..., None]


def _range_features(idx: NodeIndex) -> np.ndarray:
    deg_lo = np.where(idx.is_hinge, np.degrees(idx.lo), idx.lo)
    deg_hi = np.where(idx.is_hinge, np.degrees(idx.hi), idx.hi)
    rng = np.stack([(180.0 + deg_lo) / 360.0, (180.0 + deg_hi) / 360.0], axis=-1)
    rng = np.where(idx.is_hinge[:, None], rng, np.stack([deg_lo, deg_hi], -1))
    return np.where(idx.is_root[:, None], 0.0, rng).astype(np.float32)


def _joint_angle(d: mjx.Data, idx: NodeIndex) -> jax.Array:
    width = np.where(idx.hi > idx.lo, idx.hi - idx.lo, 1.0)
    angle = (d.qpos[idx.qpos] - idx.lo) / width
    return jnp.where(idx.is_root, 0.0, angle)


def smp(d: mjx.Data, idx: NodeIndex, root_of_body, compat: bool = False) -> jax.Array:
    """[n, 19] SMP limb features of one environment (see the module docstring)."""
    pos = d.xpos[idx.body]
    root_x = d.xpos[idx.root_body, 0]
    linvel = body_linvel(d, idx.body, root_of_body)
    angvel = d.cvel[idx.body, :3]
    one_hot = idx.one_hot
    if compat:
        pos = pos.at[:, 0].set(jnp.where(idx.is_root, 0.0, pos[:, 0]))
        shift = jnp.cross(angvel, jnp.array([1.0, 0.0, 0.0]) * -root_x)
        linvel = linvel + jnp.where(idx.is_root[:, None], shift, 0.0)
        if idx.family == "humanoid":
            one_hot = np.zeros_like(one_hot)
    else:
        pos = pos.at[:, 0].add(-root_x)
    return jnp.concatenate(
        [
            pos,
            jnp.clip(linvel, -10.0, 10.0),
            angvel,
            quat_to_expmap(d.xquat[idx.body]),
            jnp.asarray(one_hot),
            _joint_angle(d, idx)[:, None],
            jnp.asarray(_range_features(idx)),
        ],
        axis=-1,
    )


def nervenet(d: mjx.Data, idx: NodeIndex, root_of_body) -> jax.Array:
    """[n, 17] NerveNet root and joint features of one environment (see the module docstring)."""
    r = idx.root_body
    if idx.free_root:
        z, quat, vel = d.qpos[2:3], d.qpos[3:7], d.qvel[0:6]
    else:
        lin = body_linvel(d, np.array([r]), root_of_body)[0]
        z, quat, vel = d.xpos[r, 2:3], d.xquat[r], jnp.concatenate([lin, d.cvel[r, :3]])
    cfrc = jnp.clip(cfrc_ext(d)[idx.body], -1.0, 1.0)
    root = jnp.concatenate([z, quat, vel, cfrc[0]])
    joints = jnp.concatenate([d.qpos[idx.qpos][:, None], d.qvel[idx.dof][:, None], cfrc], axis=-1)
    joints = jnp.pad(joints, ((0, 0), (0, 17 - 8)))
    return jnp.where(idx.is_root[:, None], root[None, :], joints)


def general(d: mjx.Data, idx: NodeIndex, root_of_body) -> jax.Array:
    """[n, 17] general features of one environment (see the module docstring)."""
    pos = d.xpos[idx.body]
    rel = pos[:, :2] - d.xpos[idx.root_body, :2]
    linvel = jnp.clip(body_linvel(d, idx.body, root_of_body), -10.0, 10.0)
    angvel = jnp.clip(d.cvel[idx.body, :3], -10.0, 10.0)
    qvel = jnp.where(idx.is_root, 0.0, jnp.clip(d.qvel[idx.dof], -10.0, 10.0))
    return jnp.concatenate(
        [
            rel,
            pos[:, 2:],
            linvel,
            angvel,
            quat_to_expmap(d.xquat[idx.body]),
            _joint_angle(d, idx)[:, None],
            jnp.asarray(_range_features(idx)),
            qvel[:, None],
            jnp.asarray(idx.is_root, jnp.float32)[:, None],
        ],
        axis=-1,
    )


def compute(scheme: str, d: mjx.Data, idx: NodeIndex, root_of_body, smp_compat: bool) -> jax.Array:
    if scheme == "smp":
        return smp(d, idx, root_of_body, smp_compat)
    if scheme == "nervenet":
        return nervenet(d, idx, root_of_body)
    return general(d, idx, root_of_body)
