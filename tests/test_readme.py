"""The README's example runs as written (with a real file in place of path/to/robot.xml)."""

import pathlib
import re

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_readme_example_runs():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## Example\n\n```python\n(.*?)```", text, re.S).group(1)
    assert "path/to/robot.xml" in block
    namespace = {}
    exec(block.replace("path/to/robot.xml", str(ROOT / "examples" / "snake.xml")), namespace)  # noqa: S102
    env, state = namespace["env"], namespace["state"]
    assert env.names[-1] == "snake" and env.batch_size == 3 * 8
    assert state.obs.nodes.shape[:2] == (24, env.max_nodes) and state.obs.mask.shape == (24, env.max_nodes)
    assert np.isfinite(np.asarray(state.reward)).all() and state.reward.shape == (24,)
