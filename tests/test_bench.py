"""bench/scaling.py's and bench/parallel_jobs.py's arithmetic by hand (the scripts themselves run
train.py on a GPU host),
bench/actor_saturation.py on an actor of known output, and bench/episode_ends.py's reading of how
an episode ended."""

import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "bench"))

import parallel_jobs  # noqa: E402
import scaling  # noqa: E402


def test_steady_rate_leaves_out_the_first_updates(tmp_path):
    csv = tmp_path / "progress.csv"
    csv.write_text("update,env_steps,steps_per_s\n1,100,0\n2,200,10\n3,300,50\n4,400,25\n")
    assert scaling.steady(csv, 2) == pytest.approx((200 / 6, 6.0))  # updates 3 and 4: 2 s + 4 s
    assert scaling.steady(csv, 1) == pytest.approx((300 / 16, 16.0))  # and update 2's 10 s
    with pytest.raises(ValueError, match="no update after the first 4"):
        scaling.steady(csv, 4)


def test_efficiency_and_time_to_steps():
    rows = [
        {"devices": 1, "seeds": 1, "env_steps_per_s": 100.0, "startup_s": 10.0},
        {"devices": 2, "seeds": 1, "env_steps_per_s": 180.0, "startup_s": 12.0},
        {"devices": 4, "seeds": 2, "env_steps_per_s": 320.0, "startup_s": 20.0},
    ]
    out = scaling.summarise(rows, 1e4)
    assert [r["efficiency"] for r in out] == pytest.approx([1.0, 0.9, 0.8])
    assert [r["time_to_steps_s"] for r in out] == pytest.approx([110.0, 12 + 1e4 / 180, 20 + 1e4 / 160])
    assert "| 2 | 180 | 0.90 | 12 s |" in scaling.table(out, 1e4)


def test_actor_saturation_reads_the_output_before_its_tanh():
    """An MLP actor whose kernels are zero outputs its last bias on every node: with every bias c,
    the output before tanh is c, saturated (|tanh c| > 0.99) for c = 3 and not for c = 2; the
    torso, which takes no action, is not counted."""
    import actor_saturation  # noqa: PLC0415  (imports eval.py and JAX)
    import jax  # noqa: PLC0415
    from conftest import constant_output  # noqa: PLC0415

    import envs  # noqa: PLC0415
    from amorph.models import GraphSpec, PolicyConfig, make_policy  # noqa: PLC0415

    env = envs.make(["cheetah_2_back"], num_envs=3)
    policy = make_policy(PolicyConfig(kind="mlp", squash=True), GraphSpec.from_env(env))
    obs = jax.jit(env.reset)(jax.random.PRNGKey(0)).obs
    params = policy.init(jax.random.PRNGKey(1), obs)

    limbs = int(obs.mask[0].sum()) - 1
    assert actor_saturation.saturation(policy, constant_output(params, 3.0), obs) == {
        "actions": 3 * limbs,
        "median_abs_before_tanh": 3.0,
        "saturated_fraction": 1.0,
    }
    assert actor_saturation.saturation(policy, constant_output(params, -2.0), obs)["saturated_fraction"] == 0.0
    with pytest.raises(ValueError, match="no tanh on its output"):
        unsquashed = make_policy(PolicyConfig(kind="mlp", squash=False), GraphSpec.from_env(env))
        actor_saturation.saturation(unsquashed, params, obs)


def test_episode_ends_names_the_rule_that_ended_each_episode():
    """bench/episode_ends.py reads the last state a policy acted on, one control step before the
    end: within 0.1 of |angle| 1 the torso tipped, within 0.05 of a height bound it left it; an
    episode that ran every step hit the cap, whatever its state."""
    import episode_ends  # noqa: PLC0415  (imports eval.py and JAX)
    import numpy as np  # noqa: PLC0415

    length = np.array([1000, 120, 95, 130, 60, 80])
    height = np.array([0.55, 0.70, 0.62, 0.546, 1.70, 0.90])
    angle = np.array([0.95, 0.50, -0.93, 0.69, 0.0, 0.2])
    why = episode_ends.causes(length, height, angle, 1000, (0.54, 1.74))
    assert why.tolist() == ["cap", "other", "angle-", "low", "high", "other"]
    assert episode_ends.causes(np.array([50]), np.array([0.6]), np.array([0.91]), 1000, (0.54, 1.74)) == "angle+"


def test_parallel_jobs_compares_the_jobs_alone_and_together(tmp_path):
    def line(when, mode, job, update, rate):
        return f"{when} {mode} {job}: update {update:5d}  steps    409,600   {rate:8d} steps/s  return 1.0"

    log = tmp_path / "parallel.txt"
    log.write_text(
        "\n".join(
            [
                "0.0 together a: start-up 5 s: environments and model 1 s",
                line(1.0, "together", "a", 1, 0),  # no rate: left out, and not the start of the window
                line(2.0, "together", "a", 2, 90),
                line(3.0, "together", "b", 1, 0),
                line(4.0, "together", "b", 2, 40),  # the window opens here, when b logs its first rate
                line(5.0, "together", "a", 3, 60),
                line(6.0, "together", "b", 3, 50),
                line(7.0, "together", "a", 4, 80),
                line(8.0, "together", "b", 4, 45),  # after the window, which closes at a's last line (t = 7)
                line(9.0, "alone", "a", 2, 100),
                line(10.0, "alone", "b", 2, 50),
                line(11.0, "alone", "b", 3, 70),
            ]
        )
        + "\n"
    )
    out = parallel_jobs.summary(parallel_jobs.parse(log))
    # window [4, 7]: a's 60 and 80 (its 90 at t=2 came before b ran), b's 40 and 50 (median 45); alone a 100, b 60
    assert out["jobs"]["a"] == {"alone": 100, "together": 70, "updates_alone": 1, "updates_together": 2}
    assert out["jobs"]["b"]["together"] == 45 and out["jobs"]["b"]["alone"] == 60
    assert out["window_together_s"] == 3.0
    # one by one 1/100 + 1/60 per step against the slower together, 1/45
    assert out["device_time_ratio"] == pytest.approx((1 / 100 + 1 / 60) * 45)
    log.write_text(line(1.0, "together", "a", 2, 90) + "\n")
    with pytest.raises(SystemExit, match="nothing to compare"):
        parallel_jobs.summary(parallel_jobs.parse(log))
    # a job that logged rates alone but none together (its first update only) is named too
    log.write_text(line(1.0, "together", "a", 1, 0) + "\n" + line(2.0, "alone", "a", 2, 90) + "\n")
    with pytest.raises(SystemExit, match=r"no rates logged for \['a'\]"):
        parallel_jobs.summary(parallel_jobs.parse(log))
