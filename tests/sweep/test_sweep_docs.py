"""The runnable examples of docs/sweeps.md (every ```python block, in order) run and agree."""

from __future__ import annotations

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "sweeps.md"


def test_sweeps_guide_examples_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) == 6
    namespace: dict = {"__name__": "sweeps_doc"}
    for block in blocks:
        exec(compile(block, str(DOC), "exec"), namespace)
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "60 0"
    assert 0.0 < float(out[1]) <= 1.0
    assert out[2] == "60 True"  # streamed: the same count as from the list of outcomes
    # a case's stream does not depend on the number of cases
    assert out[3] == ("the first 100 cases of a 1000-case sweep are the 100 cases of a "
                      "100-case sweep: True")
    assert out[4] == "60 0"  # resumed: all 60 read back, none run
    assert out[5] == "30"
    assert len(out) == 8 and out[6].startswith("zeta=0.02: P(stable)=0.")
    for line in out[6:]:  # the exact probability 5/6 lies inside each 95 % interval
        low, high = (float(x) for x in line.split("[")[1].split("]")[0].split(","))
        assert low < 5 / 6 < high
