"""plot.py: group mean and standard error of learning curves, by hand."""

import numpy as np
import pytest

import plot


def _write(run, rows):
    run.mkdir()
    lines = ["update,env_steps,mean_return"] + [f"{i},{s},{r}" for i, (s, r) in enumerate(rows)]
    (run / "progress.csv").write_text("\n".join(lines) + "\n")


def test_group_mean_and_standard_error_by_hand(tmp_path):
    _write(tmp_path / "a", [(100, "nan"), (200, 1.0), (400, 3.0)])
    _write(tmp_path / "b", [(200, 3.0), (300, 5.0), (400, 7.0)])
    curves = [plot.read_curve(tmp_path / r, "mean_return") for r in ("a", "b")]
    steps, mean, se = plot.group_curve(curves)
    # Common range 200..400 on the union grid {200, 300, 400}; run a at 300 interpolates to 2.
    np.testing.assert_array_equal(steps, [200, 300, 400])
    np.testing.assert_allclose(mean, [2.0, 3.5, 5.0])
    # s.e. of two values x, y: |x - y| / 2.
    np.testing.assert_allclose(se, [1.0, 1.5, 2.0])
    out = tmp_path / "curves.png"
    assert plot.main(["--group", "g", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(out)]) == 0
    assert out.stat().st_size > 0


def test_missing_run_or_column(tmp_path, capsys):
    assert plot.main(["--group", "g", str(tmp_path / "none"), "--out", str(tmp_path / "x.png")]) == 1
    assert "no progress.csv" in capsys.readouterr().err
    _write(tmp_path / "a", [(100, 1.0)])
    with pytest.raises(KeyError, match="no column 'kl'"):
        plot.read_curve(tmp_path / "a", "kl")
