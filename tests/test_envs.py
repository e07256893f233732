"""MJX environments: physics against C MuJoCo, rewards, terminations, features, padding, errors."""

import chex
import jax
import jax.numpy as jnp
import mujoco
import numpy as np
import pytest
from conftest import cached_env, jitted

import envs
from envs import features
from envs.families import centipede_unhealthy, cfrc_ext

USER_XML = """
<mujoco model="snake">
  <option timestep="0.01"/>
  <worldbody>
    <geom name="floor" type="plane" size="10 10 0.1"/>
    <body name="head" pos="0 0 0.1">
      <joint name="root" type="free"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.05"/>
      <body name="tail" pos="0 0 0">
        <joint name="bend" type="hinge" axis="0 0 1" range="-60 60"/>
        <geom type="capsule" fromto="0 0 0 -0.3 0 0" size="0.05"/>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="bend" gear="5" ctrlrange="-1 1"/></actuator>
</mujoco>
"""


@pytest.fixture(scope="session")
def user_xml(tmp_path_factory):
    path = tmp_path_factory.mktemp("robots") / "snake.xml"
    path.write_text(USER_XML)
    return path


def _c_rollout(robot, qpos, qvel, actions):
    m = robot.morph.mj_model
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = qpos, qvel
    out = []
    for a in actions:
        d.ctrl[:] = a
        for _ in range(robot.frame_skip):
            mujoco.mj_step(m, d)
        out.append(d.qpos.copy())
    return np.array(out)


# One morphology of each family. Float32 MJX against float64 C MuJoCo, same start, same actions.
@pytest.mark.parametrize("name", ["walker_7_main", "hopper_3", "humanoid_2d_7_left_arm", "cheetah_7_full"])
def test_mjx_trajectory_matches_c_mujoco(name):
    env = cached_env([name], num_envs=1)
    robot = env.robots[0]
    step = jax.jit(robot.step)
    d, _ = jax.jit(robot.reset)(jax.random.PRNGKey(1))
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (50, robot.model.nu)).astype(np.float32)
    expected = _c_rollout(robot, np.asarray(d.qpos, np.float64), np.asarray(d.qvel, np.float64), actions)
    got = []
    for a in actions:
        d, *_ = step(d, jnp.asarray(a))
        got.append(np.asarray(d.qpos))
    # Stated tolerance: 2e-3 in any qpos (m or rad) over 50 control steps.
    np.testing.assert_allclose(np.array(got), expected, atol=2e-3)


def test_mjx_centipede_steps_match_c_mujoco():
    """The centipede under random full-strength actions is chaotic from its first foot strike on
    (MJX in float64 drifts from C MuJoCo as fast as in float32), so each of 50 control steps starts
    from C MuJoCo's state: the median one-step error must stay below 1e-4, the worst (a foot strike
    inside the step) below 2e-2."""
    env = cached_env(["centipede_4"], num_envs=1)
    robot = env.robots[0]
    step, refresh = jax.jit(robot.step), jax.jit(robot.refresh)
    d0, _ = jax.jit(robot.reset)(jax.random.PRNGKey(1))
    m = robot.morph.mj_model
    c = mujoco.MjData(m)
    c.qpos[:], c.qvel[:] = np.asarray(d0.qpos), np.asarray(d0.qvel)
    errors = []
    for a in np.random.default_rng(0).uniform(-1, 1, (50, m.nu)).astype(np.float32):
        d = refresh(d0.replace(qpos=jnp.asarray(c.qpos, jnp.float32), qvel=jnp.asarray(c.qvel, jnp.float32)))
        c.ctrl[:] = a
        for _ in range(robot.frame_skip):
            mujoco.mj_step(m, c)
        d, *_ = step(d, jnp.asarray(a))
        errors.append(np.abs(np.asarray(d.qpos) - c.qpos).max())
    assert np.median(errors) < 1e-4 and max(errors) < 2e-2, errors


@pytest.mark.parametrize("name", ["centipede_4", "walker_2_main"])
def test_fused_refresh_equals_steps_then_refresh(name):
    """An RK4 step ends with its refresh inside the RK4 scan (a closing forward); it must equal
    RK4 steps followed by the separate refresh (the centipede's: forward and post-constraint RNE;
    the walker's: kinematics)."""
    env = cached_env([name], num_envs=1)
    robot = env.robots[0]
    d, _ = jax.jit(robot.reset)(jax.random.PRNGKey(3))
    fused, apart = jax.jit(robot.advance_refreshed), jax.jit(lambda d, a: robot.refresh(robot.advance(d, a)))
    fields = ["qpos", "qvel", "qacc_warmstart", "time", "xpos", "xquat", "cvel", "subtree_com"]
    for a in np.random.default_rng(1).uniform(-1, 1, (3, robot.model.nu)).astype(np.float32):
        one, two = fused(d, jnp.asarray(a)), apart(d, jnp.asarray(a))
        for field in fields:
            np.testing.assert_allclose(getattr(one, field), getattr(two, field), rtol=1e-4, atol=1e-4, err_msg=field)
        if robot.needs_cfrc:
            np.testing.assert_allclose(cfrc_ext(one), cfrc_ext(two), rtol=1e-4, atol=1e-4)
        d = two


def test_mixed_batch_shapes_padding_and_graph(user_xml):
    env = cached_env(["walker_2_main", "cheetah_2_back", str(user_xml)], num_envs=2)
    reset, step = jitted(env)
    assert env.scheme == "general" and env.names == ["walker_2_main", "cheetah_2_back", "snake"]
    state = reset(jax.random.PRNGKey(0))
    b, n, f = state.obs.nodes.shape
    assert (b, n, f) == (6, 2, 17)
    actions = jnp.asarray(np.random.default_rng(0).uniform(-1, 1, (b, n)), jnp.float32)
    for _ in range(3):
        state = step(state, actions)
    assert np.isfinite(state.obs.nodes).all() and np.isfinite(state.reward).all()
    assert state.reward.shape == state.done.shape == (6,)
    np.testing.assert_array_equal(state.obs.morph_id, [0, 0, 1, 1, 2, 2])
    assert state.obs.mask.all()  # each robot has two nodes
    g = env.graph("morphology")
    assert g["adjacency"].shape == (3, 2, 2) and g["adjacency"][0, 1, 0] and g["adjacency"][0, 0, 1]
    assert set(state.metrics) == {"forward", "ctrl", "alive"}
    np.testing.assert_array_equal(np.asarray(state.metrics["alive"])[2:4], 0.0)  # cheetahs have no alive bonus


def test_step_does_not_retrace(walker_env):
    reset, _ = jitted(walker_env)

    @jax.jit
    @chex.assert_max_traces(n=1)
    def step(state, action):
        return walker_env.step(state, action)

    state = reset(jax.random.PRNGKey(0))
    action = jnp.zeros((walker_env.batch_size, walker_env.max_nodes))
    for _ in range(3):
        state = step(state, action)
    assert state.obs.nodes.shape == (2, 7, 19)


def test_padding_invariance_of_real_node_features():
    small = cached_env(["walker_2_main"], num_envs=2)
    padded = cached_env(["walker_2_main"], num_envs=2, max_nodes=5)
    (reset_a, step_a), (reset_b, step_b) = jitted(small), jitted(padded)
    key = jax.random.PRNGKey(3)
    sa, sb = reset_a(key), reset_b(key)
    act = jnp.full((2, 5), 0.7)
    for _ in range(3):
        sa, sb = step_a(sa, act[:, :2]), step_b(sb, act.at[:, 2:].set(-1.0))
    np.testing.assert_array_equal(sa.obs.nodes, sb.obs.nodes[:, :2])
    np.testing.assert_array_equal(sb.obs.nodes[:, 2:], 0.0)
    assert not sb.obs.mask[:, 2:].any()
    np.testing.assert_array_equal(sa.reward, sb.reward)


def test_walker_reward_and_termination_by_hand(walker_env):
    robot = walker_env.robots[0]
    d, _ = jax.jit(robot.reset)(jax.random.PRNGKey(0))
    action = jnp.asarray([0.5, -0.5, 1.0, 0.0, 0.2, -1.0])
    after, _, terms, term = jax.jit(robot.step)(d, action)
    dt = 0.002 * 4
    forward = (float(after.qpos[0]) - float(d.qpos[0])) / dt
    ctrl = -1e-3 * (0.25 + 0.25 + 1.0 + 0.04 + 1.0)  # sum of squared actions is 2.54
    np.testing.assert_allclose(float(terms["forward"]), forward, rtol=1e-5)
    np.testing.assert_allclose(float(terms["ctrl"]), ctrl, rtol=1e-6)
    assert float(terms["alive"]) == 1.0 and not bool(term)
    # walker_7 ends outside the root height band (0.8, 2.0) or beyond |torso angle| 1.
    info = envs.families.StepInfo(d, d.replace(qpos=d.qpos.at[1].set(0.79)), action, dt, robot.consts)
    assert bool(robot.family.terminated(info))
    info = envs.families.StepInfo(d, d.replace(qpos=d.qpos.at[2].set(-1.01)), action, dt, robot.consts)
    assert bool(robot.family.terminated(info))


def test_centipede_reward_terms_against_c_mujoco():
    env = cached_env(["centipede_4"], num_envs=1)
    robot = env.robots[0]
    step = jax.jit(robot.step)
    d, _ = jax.jit(robot.reset)(jax.random.PRNGKey(2))
    for _ in range(10):  # fall onto the floor
        d, *_ = step(d, jnp.zeros(robot.model.nu))
    action = np.linspace(-1, 1, robot.model.nu).astype(np.float32)
    after, nodes, terms, _ = step(d, jnp.asarray(action))
    m = robot.morph.mj_model
    last = m.body("torso_1").id
    forward = (float(after.xipos[last, 0]) - float(d.xipos[last, 0])) / 0.05
    np.testing.assert_allclose(float(terms["forward"]), forward, rtol=1e-5)
    # cfrc_ext of C MuJoCo at the state MJX reached, through mj_rnePostConstraint.
    c = mujoco.MjData(m)
    c.qpos[:], c.qvel[:], c.ctrl[:] = np.asarray(after.qpos), np.asarray(after.qvel), action
    mujoco.mj_forward(m, c)
    mujoco.mj_rnePostConstraint(m, c)
    np.testing.assert_allclose(float(terms["ctrl"]), -(2 / 4) * np.sum(action**2), rtol=1e-5)
    contact = -(2e-3 / 4) * np.sum(np.clip(c.cfrc_ext, -1, 1) ** 2)
    assert abs(contact) > 0  # the feet touch the floor
    np.testing.assert_allclose(float(terms["contact"]), contact, rtol=0.05, atol=1e-5)
    # NerveNet root features: z, quaternion, 6 velocities, clipped cfrc_ext of torso_0.
    root = np.concatenate([c.qpos[2:7], c.qvel[:6], np.clip(c.cfrc_ext[1], -1, 1)])
    np.testing.assert_allclose(np.asarray(nodes[0]), root, atol=5e-3)


def test_smp_features_against_c_mujoco_and_compat_mode():
    env = cached_env(["walker_7_main"], num_envs=2)
    robot = env.robots[0]
    d, nodes = jax.jit(robot.reset)(jax.random.PRNGKey(5))
    d = d.replace(qpos=d.qpos.at[0].set(0.7), qvel=d.qvel.at[2].set(0.8))
    d = jax.jit(robot.refresh)(d)
    nodes = np.asarray(robot.observe(d))
    compat = np.asarray(features.smp(d, robot.idx, robot.root_of_body, compat=True))
    m = robot.morph.mj_model
    c = mujoco.MjData(m)
    c.qpos[:], c.qvel[:] = np.asarray(d.qpos), np.asarray(d.qvel)
    mujoco.mj_forward(m, c)
    vel = np.zeros(6)
    for i, body in enumerate(robot.idx.body):
        mujoco.mj_objectVelocity(m, c, mujoco.mjtObj.mjOBJ_XBODY, body, vel, 0)  # at the body frame origin
        pos = c.xpos[body] - np.array([c.xpos[1, 0], 0, 0])
        np.testing.assert_allclose(nodes[i, 0:3], pos, atol=1e-5)
        np.testing.assert_allclose(nodes[i, 3:6], np.clip(vel[3:], -10, 10), atol=1e-4)
        np.testing.assert_allclose(nodes[i, 6:9], vel[:3], atol=1e-4)
        expmap = np.zeros(3)
        mujoco.mju_quat2Vel(expmap, c.xquat[body], 1.0)
        np.testing.assert_allclose(nodes[i, 9:12], expmap, atol=1e-4)
    # left2_joint, range -75..75 deg: angle (q + 75deg) / 150deg; range ((180-75)/360, (180+75)/360).
    q = c.qpos[m.joint("left2_joint").qposadr[0]]
    np.testing.assert_allclose(nodes[2, 16], (np.degrees(q) + 75) / 150, atol=1e-5)
    np.testing.assert_allclose(nodes[2, 17:19], [105 / 360, 255 / 360], atol=1e-6)
    np.testing.assert_array_equal(nodes[0, 16:19], 0.0)
    np.testing.assert_array_equal(nodes[:, 12:16].argmax(1), [0, 1, 2, 3, 1, 2, 3])
    # compat (a): the root reports x = 0, the others their absolute x.
    assert compat[0, 0] == 0.0
    np.testing.assert_allclose(compat[1:, 0], c.xpos[robot.idx.body[1:], 0], atol=1e-5)


@pytest.mark.parametrize("reset_pool", [None, 0], ids=["pool", "fresh"])
def test_truncation_and_fresh_random_resets(reset_pool):
    env = cached_env(["cheetah_2_back"], num_envs=2, episode_length=3, reset_pool=reset_pool)
    reset, step = jitted(env)
    state = reset(jax.random.PRNGKey(0))
    starts = [np.asarray(state.obs.nodes)]
    action = jnp.zeros((2, env.max_nodes))
    for t in range(6):
        state = step(state, action)
        ended = t % 3 == 2
        np.testing.assert_array_equal(state.done, float(ended))
        np.testing.assert_array_equal(state.info["truncation"], float(ended))
        if ended:
            starts.append(np.asarray(state.obs.nodes))
            assert (state.info["final_length"] == 3).all()
            assert not np.allclose(state.info["last_obs"], state.obs.nodes)
    assert not np.allclose(starts[0][0], starts[0][1])  # environments differ
    assert not np.allclose(starts[1], starts[2])  # every episode starts from a new random state
    if reset_pool is None:  # the starts are draws from the pool made at reset
        pool = np.asarray(state.info["start_pool"][0][1])
        assert pool.shape[0] == envs.batch.DEFAULT_POOL
        for start in np.concatenate(starts[1:]):
            assert np.abs(pool - start[: pool.shape[1]]).max(axis=(1, 2)).min() == 0.0
    else:
        assert "start_pool" not in state.info


def test_centipede_starts_are_redrawn_until_healthy():
    """centipede_12's reset noise accumulates along its torso chain: about 30% of the draws fail
    SPEC's checks. Every start state, at reset and at auto-reset, must pass them."""
    env = cached_env(["centipede_12"], num_envs=16, physics="fast", episode_length=1)
    robot = env.robots[0]
    raw = jax.vmap(lambda k: robot.start_is_terminal(robot._draw(k)))
    assert 0.1 < float(jnp.mean(raw(jax.random.split(jax.random.PRNGKey(0), 64)))) < 0.6  # the draws do fail
    reset, step = jitted(env)
    state = reset(jax.random.PRNGKey(0))
    unhealthy = jax.vmap(lambda d: centipede_unhealthy(d, robot.consts["torsos"]))
    assert not unhealthy(state.pipeline_state[0]).any()
    state = step(state, jnp.zeros((env.batch_size, env.max_nodes)))
    assert (state.done == 1).all()  # every episode truncated after one step: all restarted
    assert not unhealthy(state.pipeline_state[0]).any()


def test_bad_input_errors(tmp_path):
    with pytest.raises(KeyError, match="unknown morphology 'walker_9_main'"):
        envs.make(["walker_9_main"])
    with pytest.raises(ValueError, match="reset_pool must be >= 0"):
        envs.make(["hopper_3"], reset_pool=-1)
    bad = tmp_path / "broken.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(envs.MorphologyError, match="broken.xml: MuJoCo cannot load"):
        envs.load(bad)
    passive = tmp_path / "passive.xml"
    passive.write_text(USER_XML.replace('<actuator><motor joint="bend" gear="5" ctrlrange="-1 1"/></actuator>', ""))
    with pytest.raises(envs.MorphologyError, match="no actuators"):
        envs.load(passive)
    ball = tmp_path / "ball.xml"
    ball.write_text(
        USER_XML.replace('type="hinge" axis="0 0 1" range="-60 60"', 'type="ball"').replace(
            '<motor joint="bend" gear="5" ctrlrange="-1 1"/>', '<motor joint="root" gear="1 0 0 0 0 0"/>'
        )
    )
    with pytest.raises(envs.MorphologyError, match="'bend' has unsupported type 'ball'"):
        envs.load(ball)
    with pytest.raises(FileNotFoundError, match="no such XML file"):
        envs.load(tmp_path / "missing.xml")
    with pytest.raises(ValueError, match="num_envs must be >= 1"):
        envs.make(["walker_2_main"], num_envs=0)
    with pytest.raises(ValueError, match="unknown features"):
        envs.make(["walker_2_main"], features="pixels")
    with pytest.raises(ValueError, match="max_nodes=1 is smaller"):
        envs.make(["walker_2_main"], max_nodes=1)
