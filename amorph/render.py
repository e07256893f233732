"""Pictures of a trained policy: rollout videos and transformer attention maps.

Rendering is offscreen through MuJoCo's own renderer. On a machine without a display set
MUJOCO_GL=egl (Mesa's software EGL on a CPU machine, the driver's EGL on a GPU) or
MUJOCO_GL=osmesa; eval.py picks egl when nothing is set.

    record(env, policy, params, policy_input, key, steps)  -> Recording (one row per morphology)
    write_video(env, recording, "out.mp4")                 the rollouts one after another
    plot_attention(env, recording, "attention.png")        thesis figures 6.6-6.8 for one robot
"""

from __future__ import annotations

import dataclasses
import pathlib

import jax
import numpy as np

from amorph import rollout


@dataclasses.dataclass
class Recording:
    """The first environment of every morphology over `steps` control steps (host arrays)."""

    qpos: list[np.ndarray]  # per morphology [T, nq]
    alive: np.ndarray  # [T, K] 1 until the first episode ends
    ret: np.ndarray  # [T, K] return so far
    attention: np.ndarray | None  # [T, L, K, H, N, N] (transformer policies)
    nodes: np.ndarray  # [T, K, N, F] raw node features


def record(env, policy, params, policy_input, key, steps: int, deterministic: bool = True) -> Recording:
    rows = np.arange(len(env.morphologies)) * env.num_envs

    def keep(state, extras, alive, ret):
        out = {
            "qpos": [d.qpos[0] for d in state.pipeline_state],
            "alive": alive[rows],
            "ret": ret[rows],
            "nodes": state.obs.nodes[rows],
        }
        if "attention" in extras:
            out["attention"] = extras["attention"][:, rows]
        return out

    _, _, out = rollout.first_episodes(env, policy, params, policy_input, key, steps, deterministic, keep)
    out = jax.device_get(out)
    return Recording(
        qpos=[np.asarray(q) for q in out["qpos"]],
        alive=np.asarray(out["alive"]),
        ret=np.asarray(out["ret"]),
        attention=np.asarray(out["attention"]) if "attention" in out else None,
        nodes=np.asarray(out["nodes"]),
    )


def frames(morph, qpos: np.ndarray, captions: list[str], size=(288, 384)):
    """Yield RGB frames [H, W, 3] uint8 of `morph` at each qpos, a caption drawn on each."""
    import mujoco  # noqa: PLC0415
    from PIL import Image, ImageDraw  # noqa: PLC0415

    model = morph.mj_model
    data = mujoco.MjData(model)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    camera.trackbodyid = morph.root_body
    mujoco.mj_forward(model, data)
    span = float(np.ptp(data.xpos[1:], axis=0).max())  # the robot's own size (model.stat counts the floor)
    camera.distance = max(2.5, 4.0 * span)
    camera.azimuth, camera.elevation = 90.0, -15.0
    with mujoco.Renderer(model, *size) as renderer:
        for q, caption in zip(qpos, captions, strict=True):
            data.qpos[:] = q
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera)
            image = Image.fromarray(renderer.render())
            ImageDraw.Draw(image).text((6, 4), caption, fill=(255, 255, 255))
            yield np.asarray(image)


def write_video(env, rec: Recording, path, fps: int = 30) -> pathlib.Path:
    """Every morphology's first episode (until it ends or the recording does), one after another,
    at about real time: frames are strided to `fps` from the control rate."""
    import imageio.v2 as imageio  # noqa: PLC0415

    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with imageio.get_writer(path, fps=fps) as writer:
        for k, robot in enumerate(env.robots):
            stride = max(1, round(1.0 / (robot.dt * fps)))
            last = int(rec.alive[:, k].sum())
            ts = np.arange(0, max(last, 1), stride)
            captions = [f"{robot.morph.name}  step {t}  return {rec.ret[t, k]:.0f}" for t in ts]
            for frame in frames(robot.morph, rec.qpos[k][ts], captions):
                writer.append_data(frame)
    return path


def plot_attention(env, rec: Recording, path, morph: int = 0, snapshots: int = 6) -> pathlib.Path:
    """For one morphology's rollout: the head-averaged masks of the last layer at `snapshots`
    times (thesis fig. 6.6), the column sums of the first layer over time (fig. 6.7: how much the
    other nodes attend to each node), and each layer's cumulative absolute change of the masks
    (fig. 6.8)."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    if rec.attention is None:
        raise ValueError("this policy has no attention (only transformer policies do)")
    m = env.morphologies[morph]
    n = m.num_nodes
    steps = max(int(rec.alive[:, morph].sum()), 2)
    att = rec.attention[:steps, :, morph, :, :n, :n].mean(2)  # [T, L, N, N] averaged over heads
    layers = att.shape[1]
    names = [name.split("/")[-1] for name in m.node_names]
    fig = plt.figure(figsize=(2.2 * snapshots, 7.5))
    grid = fig.add_gridspec(2, snapshots, height_ratios=[1, 1.1])
    for i, t in enumerate(np.linspace(0, steps - 1, snapshots).astype(int)):
        ax = fig.add_subplot(grid[0, i])
        ax.imshow(att[t, -1], vmin=0, vmax=1, cmap="viridis")
        ax.set_title(f"step {t}", fontsize=8)
        ax.set_xticks(range(n), names, rotation=90, fontsize=6)
        ax.set_yticks(range(n), names if i == 0 else [], fontsize=6)
    half = snapshots // 2
    ax = fig.add_subplot(grid[1, :half])
    for j in range(n):
        ax.plot(att[:, 0, :, j].sum(-1), label=names[j], lw=1)
    ax.set_xlabel("control step")
    ax.set_ylabel("column sum, layer 1")
    ax.legend(fontsize=6, ncol=2)
    bx = fig.add_subplot(grid[1, half:])
    change = np.abs(np.diff(att, axis=0)).sum((-1, -2)).cumsum(0)  # [T - 1, L]
    for layer in range(layers):
        bx.plot(change[:, layer], label=f"layer {layer + 1}")
    bx.set_xlabel("control step")
    bx.set_ylabel("cumulative |change| of the mask")
    bx.legend(fontsize=7)
    fig.suptitle(f"attention of the last layer within a {m.name} rollout", fontsize=10)
    fig.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
