"""Physics step with one `mjx.forward` in its compiled graph.

`mjx.step` with the RK4 integrator evaluates the dynamics four times, and MJX writes those four
evaluations out one after another (a forward, then a scan of three more stages, unrolled). For a
deep tree such as centipede_20 that graph is what compilation spends its time on. `rk4_step`
computes the same classical Runge-Kutta step as MuJoCo's `mj_RungeKutta` (tableau A = diag(1/2,
1/2, 1), B = (1/6, 1/3, 1/3, 1/6)) as a `lax.scan` over the four stages whose body holds the one
forward: stage 0 has A = 0, so it evaluates the start state itself. Every stage warm-starts the
constraint solver from the same `qacc_warmstart`, and the step saves the last stage's
acceleration for the next one, as MJX does.

`physics_steps(model, d, n, integrate)` runs n physics steps: this RK4 step where `integrate` is
given (RK4 models without activation states, see `uses_rk4_step`), `mjx.step` otherwise (Euler is
already one forward per step).

`rk4_steps_forwarded(model, d, n, integrate)` is `mjx.forward` of n RK4 steps' result, as one scan
of 4n + 1 forward evaluations: the closing forward (the refresh the observation and reward read)
is stage 0 of a next step, so the compiled graph still holds one forward.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import mujoco
import numpy as np
from mujoco import mjx

_A = np.array([0.0, 0.5, 0.5, 1.0], np.float32)  # stage i evaluates at start + A[i] * dt * slope of stage i-1
_B = np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6], np.float32)  # weights of the stage slopes


class PositionIntegrator:
    """qpos + dt * qvel on the joint manifold (MuJoCo's mj_integratePos), from the model's joints."""

    def __init__(self, mj_model: mujoco.MjModel):
        lin_q, lin_v, quat_q, quat_v = [], [], [], []
        for j in range(mj_model.njnt):
            q, v = int(mj_model.jnt_qposadr[j]), int(mj_model.jnt_dofadr[j])
            kind = mj_model.jnt_type[j]
            if kind == mujoco.mjtJoint.mjJNT_FREE:
                lin_q += [q, q + 1, q + 2]
                lin_v += [v, v + 1, v + 2]
                quat_q.append(q + 3)
                quat_v.append(v + 3)
            elif kind == mujoco.mjtJoint.mjJNT_BALL:
                quat_q.append(q)
                quat_v.append(v)
            else:  # hinge, slide
                lin_q.append(q)
                lin_v.append(v)
        self.lin_q, self.lin_v = np.asarray(lin_q, np.int32), np.asarray(lin_v, np.int32)
        self.quat_q = np.asarray(quat_q, np.int32)[:, None] + np.arange(4)
        self.quat_v = np.asarray(quat_v, np.int32)[:, None] + np.arange(3)

    def __call__(self, qpos: jax.Array, qvel: jax.Array, dt) -> jax.Array:
        qpos = qpos.at[self.lin_q].add(dt * qvel[self.lin_v])
        if self.quat_q.size:
            quat = _quat_integrate(qpos[self.quat_q], qvel[self.quat_v], dt)
            qpos = qpos.at[self.quat_q].set(quat)
        return qpos


def _quat_integrate(quat: jax.Array, omega: jax.Array, dt) -> jax.Array:
    """Rotate unit quaternions [J, 4] by local angular velocities [J, 3] over dt, renormalised."""
    speed = jnp.linalg.norm(omega, axis=-1, keepdims=True)
    axis = omega / jnp.where(speed > 0, speed, 1.0)
    half = 0.5 * speed * dt
    rot = jnp.concatenate([jnp.cos(half), axis * jnp.sin(half)], axis=-1)
    w1, v1 = quat[:, :1], quat[:, 1:]
    w2, v2 = rot[:, :1], rot[:, 1:]
    w = w1 * w2 - jnp.sum(v1 * v2, axis=-1, keepdims=True)
    v = w1 * v2 + w2 * v1 + jnp.cross(v1, v2)
    out = jnp.concatenate([w, v], axis=-1)
    return out / jnp.linalg.norm(out, axis=-1, keepdims=True)


def uses_rk4_step(mj_model: mujoco.MjModel) -> bool:
    return mj_model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4 and mj_model.na == 0


def _at_stage(d: mjx.Data, qpos0, qvel0, t0, a, vel, acc, dt, integrate: PositionIntegrator) -> mjx.Data:
    """The state an RK4 stage evaluates: the step's start moved A * dt along the previous slope."""
    return d.replace(qpos=integrate(qpos0, a * vel, dt), qvel=qvel0 + a * dt * acc, time=t0 + a * dt)


def _step_end(qpos0, qvel0, t0, vel_sum, acc_sum, dt, integrate: PositionIntegrator):
    """(qpos, qvel, time) after an RK4 step, from its start and its B-weighted slope sums."""
    return integrate(qpos0, vel_sum, dt), qvel0 + dt * acc_sum, t0 + dt


def rk4_step(model: mjx.Model, d: mjx.Data, integrate: PositionIntegrator) -> mjx.Data:
    """One RK4 physics step (see the module docstring)."""
    dt = model.opt.timestep
    qpos0, qvel0, t0 = d.qpos, d.qvel, d.time

    def stage(carry, tableau):
        prev_vel, prev_acc, vel_sum, acc_sum, d = carry
        a, b = tableau
        d = mjx.forward(model, _at_stage(d, qpos0, qvel0, t0, a, prev_vel, prev_acc, dt, integrate))
        return (d.qvel, d.qacc, vel_sum + b * d.qvel, acc_sum + b * d.qacc, d), None

    zeros = jnp.zeros_like(qvel0)
    carry = (qvel0, zeros, zeros, zeros, d)
    (_, _, vel_sum, acc_sum, d), _ = jax.lax.scan(stage, carry, (jnp.asarray(_A), jnp.asarray(_B)))
    qpos, qvel, time = _step_end(qpos0, qvel0, t0, vel_sum, acc_sum, dt, integrate)
    return d.replace(qpos=qpos, qvel=qvel, time=time, qacc_warmstart=d.qacc)


def physics_steps(model: mjx.Model, d: mjx.Data, n: int, integrate: PositionIntegrator | None) -> mjx.Data:
    """n physics steps; `integrate` given means the one-forward RK4 step, None means mjx.step."""
    if integrate is None:
        one = lambda _, x: mjx.step(model, x)  # noqa: E731
    else:
        one = lambda _, x: rk4_step(model, x, integrate)  # noqa: E731
    return jax.lax.fori_loop(0, n, one, d)


class _Evaluation(NamedTuple):
    """What `rk4_steps_forwarded` carries from one forward evaluation to the next."""

    qpos0: jax.Array  # [nq] start of the current RK4 step
    qvel0: jax.Array  # [nv]
    t0: jax.Array  # [] its time
    warm: jax.Array  # [nv] the step's solver warm start (the previous step's last qacc)
    vel: jax.Array  # [nv] the last evaluation's qvel and qacc: the next stage's slope
    acc: jax.Array  # [nv]
    vel_sum: jax.Array  # [nv] B-weighted sums of the current step's stage slopes
    acc_sum: jax.Array  # [nv]
    d: mjx.Data  # the last evaluation


def rk4_steps_forwarded(model: mjx.Model, d: mjx.Data, n: int, integrate: PositionIntegrator) -> mjx.Data:
    """`mjx.forward(model, physics_steps(model, d, n, integrate))` with one forward compiled.

    Evaluation j (0 .. 4n) is stage j % 4 of step j // 4; each stage-0 evaluation after the first
    first closes the previous step (qpos, qvel, time, warm start) as `rk4_step` ends one."""
    dt = model.opt.timestep

    def evaluation(c: _Evaluation, j):
        stage = j % 4
        close = (stage == 0) & (j > 0)  # a step just ended
        end = _step_end(c.qpos0, c.qvel0, c.t0, c.vel_sum, c.acc_sum, dt, integrate)
        qpos0, qvel0, t0 = (jnp.where(close, new, old) for new, old in zip(end, (c.qpos0, c.qvel0, c.t0), strict=True))
        warm = jnp.where(close, c.d.qacc, c.warm)
        vel_sum, acc_sum = (jnp.where(close, 0.0, x) for x in (c.vel_sum, c.acc_sum))
        a, b = jnp.asarray(_A)[stage], jnp.asarray(_B)[stage]
        d = _at_stage(c.d, qpos0, qvel0, t0, a, c.vel, c.acc, dt, integrate).replace(qacc_warmstart=warm)
        d = mjx.forward(model, d)
        return _Evaluation(qpos0, qvel0, t0, warm, d.qvel, d.qacc, vel_sum + b * d.qvel, acc_sum + b * d.qacc, d), None

    zeros = jnp.zeros_like(d.qvel)
    start = _Evaluation(d.qpos, d.qvel, d.time, d.qacc_warmstart, zeros, zeros, zeros, zeros, d)
    return jax.lax.scan(evaluation, start, jnp.arange(4 * n + 1))[0].d
