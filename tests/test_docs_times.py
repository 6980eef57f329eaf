"""Absolute times in README.md and docs/index.md state the machine and its conditions, and
the two pages give the same reproduce time (issue 16, item 20)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _reproduce_row() -> str:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    return next(ln for ln in readme.splitlines() if ln.startswith("| `gncbench reproduce`"))


def test_readme_benchmarks_state_the_machine_and_its_load():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    intro = readme[readme.index("## Benchmarks"):readme.index("| what | gncbench")]
    assert "2-core" in intro and "no other work running" in intro and "load average" in intro
    row = _reproduce_row()
    assert "idle" in row and "load average" in row


def test_index_gives_the_readme_reproduce_time_with_its_conditions():
    idle = re.search(r"(\d+\.\d) s \(the time it prints; 2 cores, idle\)", _reproduce_row())
    assert idle, _reproduce_row()
    quick = re.search(r"`--quick`: (\d+\.\d) s on the same 2 cores", _reproduce_row())
    assert quick, _reproduce_row()
    index = " ".join((ROOT / "docs" / "index.md").read_text(encoding="utf-8").split())
    assert f"{idle.group(1)} s on the 2-core development machine with no other work running" \
        in index
    assert f"{quick.group(1)} s on the same 2 cores shared with other jobs, load average" \
        in index
    # no other absolute reproduce time in the guide's start page
    times = re.findall(r"about \d+ s\b", index)
    assert not times, times
