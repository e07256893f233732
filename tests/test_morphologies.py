"""The generated models: regeneration, MuJoCo loading, counts, graphs, benchmark splits."""

import mujoco
import numpy as np
import pytest
from mujoco import mjx

import envs
import morphologies
from morphologies import generate


def test_regenerating_reproduces_committed_files():
    models = generate.all_models()
    assert len(models) == 15 + 6 + 3 + 8 + 15
    for name, (folder, text) in models.items():
        path = generate.XML_DIR / folder / f"{name}.xml"
        assert path.read_text() == text, f"{path} differs from its generator; run python -m morphologies.generate"
    assert set(morphologies.names()) == set(models)


@pytest.mark.parametrize("name", morphologies.names())
def test_every_model_loads_steps_in_c_mujoco_and_converts_to_mjx(name):
    m = mujoco.MjModel.from_xml_path(str(morphologies.path(name)))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    for _ in range(100):
        d.ctrl[:] = rng.uniform(-1, 1, m.nu)
        mujoco.mj_step(m, d)
    assert np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
    mjx.put_model(m)  # raises for anything MJX does not support
    morph = envs.load(name)
    assert morph.num_nodes == m.nu + 1
    assert sorted(morph.node_actuator[1:]) == list(range(m.nu))
    assert (morph.parents[1:] < np.arange(1, morph.num_nodes)).all()


@pytest.mark.parametrize("n, nq, nu", [(4, 17, 10), (6, 23, 16), (20, 65, 58), (3, None, 6), (2, 11, 4)])
def test_centipede_sizes(n, nq, nu):
    m = mujoco.MjModel.from_xml_string(generate.centipede_xml(n))
    assert m.nu == nu
    if nq is not None:
        assert m.nq == nq
    if n % 2 == 0:
        assert m.nu == 3 * n - 2


def test_centipede_motor_order_and_nervenet_edges():
    morph = envs.load("centipede_4")
    m = morph.mj_model
    motors = [m.actuator(i).name for i in range(m.nu)]
    assert motors == [
        "lefthip_0",
        "ankle_0",
        "righthip_1",
        "ankle_1",
        "lefthip_2",
        "ankle_2",
        "righthip_3",
        "ankle_3",
        "body_1",
        "bodyupdown_1",
    ]
    assert morph.node_names == (
        "torso_0",
        "lefthip_0",
        "ankle_0",
        "righthip_1",
        "ankle_1",
        "body_1",
        "bodyupdown_1",
        "lefthip_2",
        "ankle_2",
        "righthip_3",
        "ankle_3",
    )
    names = morph.node_names
    edges = {frozenset((names[s], names[r])) for s, r in morph.edges("morphology").T}
    expected = {
        ("torso_0", "lefthip_0"),
        ("torso_0", "righthip_1"),
        ("torso_0", "body_1"),
        ("lefthip_0", "ankle_0"),
        ("righthip_1", "ankle_1"),
        ("body_1", "bodyupdown_1"),
        ("body_1", "lefthip_2"),
        ("body_1", "righthip_3"),
        ("lefthip_2", "ankle_2"),
        ("righthip_3", "ankle_3"),
    }
    assert edges == {frozenset(e) for e in expected}


def test_odd_centipede_last_torso_has_one_leg_and_unactuated_body_joints():
    m = mujoco.MjModel.from_xml_path(str(morphologies.path("centipede_5")))
    motors = {m.actuator(i).name for i in range(m.nu)}
    assert "lefthip_4" in motors and "righthip_5" not in {m.joint(j).name for j in range(m.njnt)}
    assert "body_2" not in motors and "body_1" in motors
    assert m.nu == 12


def test_walker_parents_and_variants():
    assert list(envs.load("walker_7_main").parents) == [-1, 0, 1, 2, 0, 4, 5]
    assert envs.load("walker_7_main").node_names[1:4] == ("left1_joint", "left2_joint", "left3_joint")
    for k in range(2, 8):
        assert envs.load(f"walker_{k}_main").num_nodes == k
    assert list(envs.load("walker_5_main").parents) == [-1, 0, 1, 0, 3]


def test_variants_keep_world_positions():
    full = mujoco.MjModel.from_xml_path(str(morphologies.path("cheetah_7_full")))
    part = mujoco.MjModel.from_xml_path(str(morphologies.path("cheetah_4_front")))
    df, dp = mujoco.MjData(full), mujoco.MjData(part)
    mujoco.mj_kinematics(full, df)
    mujoco.mj_kinematics(part, dp)
    for b in range(1, part.nbody):
        name = part.body(b).name
        np.testing.assert_allclose(dp.xpos[b], df.xpos[full.body(name).id], atol=1e-12)
    for name, count in [("cheetah_2_back", 2), ("cheetah_5_balanced", 5), ("humanoid_2d_8_left_knee", 8)]:
        assert envs.load(name).num_nodes == count


def test_reference_masses_match_model_tables():
    expected = {
        "walker_7_main": 33.5314,
        "hopper_5": 18.6014,
        "humanoid_2d_9_full": 42.1160,
        "cheetah_7_full": 21.1837,
        "centipede_4": 15.2882,
    }
    for name, mass in expected.items():
        m = mujoco.MjModel.from_xml_path(str(morphologies.path(name)))
        assert abs(m.body_mass.sum() - mass) < 1e-3, name


def test_benchmark_splits():
    walker = morphologies.benchmark("walker++")
    assert walker.train == ("walker_2_main", "walker_4_main", "walker_5_main", "walker_7_main")
    assert walker.test == ("walker_3_main", "walker_6_main")
    cheetah = morphologies.benchmark("cheetah++")
    assert len(cheetah.train) == 12 and set(cheetah.test) == {"cheetah_3_balanced", "cheetah_5_back", "cheetah_6_front"}
    humanoid = morphologies.benchmark("humanoid++")
    assert len(humanoid.train) == 6 and len(humanoid.test) == 2
    cwhh = morphologies.benchmark("cwhh++")
    assert len(cwhh.train) == 12 + 4 + 6 + 3
    assert morphologies.resolve(["walker++", "hopper_3"], split="test") == [
        "walker_3_main",
        "walker_6_main",
        "hopper_3",
    ]
    with pytest.raises(KeyError, match="unknown benchmark"):
        morphologies.benchmark("walker+++")


def test_topologies_of_walker_7_by_hand():
    morph = envs.load("walker_7_main")

    def pairs(topology):
        return {(int(s), int(r)) for s, r in morph.edges(topology).T}

    tree = {(0, 1), (1, 2), (2, 3), (0, 4), (4, 5), (5, 6)}
    assert pairs("morphology") == tree | {(r, s) for s, r in tree}
    star = {(0, i) for i in range(1, 7)}
    assert pairs("star") == star | {(r, s) for s, r in star}
    line = {(i, i + 1) for i in range(6)}
    assert pairs("line") == line | {(r, s) for s, r in line}
    assert pairs("full") == {(s, r) for s in range(7) for r in range(7) if s != r}
    assert pairs("none") == set()
    assert list(morph.tree_parents("line")) == [-1, 0, 1, 2, 3, 4, 5]
    with pytest.raises(ValueError, match="not a tree"):
        morph.tree_parents("full")
    with pytest.raises(ValueError, match="unknown topology"):
        morph.edges("ring")
