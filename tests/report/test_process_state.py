"""Library calls leave the process alone: matplotlib's backend, pyplot, the warning filters.

Run in a child process that chose its own backend (``svg``), as a user's interactive session
would have one: the report must not switch it to Agg, nor import pyplot.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

CODE = r"""
import sys, warnings
import matplotlib
matplotlib.use("svg")
import numpy as np
from gncbench.report import figures_tether
from gncbench.report.build import reproduce
from gncbench.tether.design_maps import design_map
import _fake_section  # imports done (SciPy adds warning filters when imported), then the calls
backend, filters = matplotlib.get_backend(), list(warnings.filters)

reproduce(sys.argv[1] + "/report", builders=["_fake_section"], show_progress=False)
dm = design_map(np.array([3.0, 4.0]), np.array([1.0]))
figures_tether.save(figures_tether.design_map_figure(dm), sys.argv[1] + "/map.png")

assert matplotlib.get_backend() == backend, matplotlib.get_backend()
assert list(warnings.filters) == filters
assert "matplotlib.pyplot" not in sys.modules
print("unchanged")
"""


@pytest.mark.slow
def test_report_and_tether_map_leave_backend_and_warning_filters(tmp_path, subprocess_env):
    env = dict(subprocess_env)
    env.pop("MPLBACKEND", None)
    env["PYTHONPATH"] = str(Path(__file__).parent) + ":" + env["PYTHONPATH"]
    res = subprocess.run([sys.executable, "-c", CODE, str(tmp_path)], env=env,
                         capture_output=True, text=True, timeout=600, check=False)
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip().endswith("unchanged")
    assert (tmp_path / "map.png").stat().st_size > 1000
    assert (tmp_path / "report" / "figures" / "fake_line.png").stat().st_size > 1000


def test_no_pyplot_and_no_backend_switch_in_the_package():
    """The figures are :class:`matplotlib.figure.Figure`: no module imports pyplot or calls
    ``matplotlib.use`` (a source scan of the whole package)."""
    import gncbench

    root = Path(gncbench.__file__).parent
    found = [f"{p.relative_to(root)}" for p in sorted(root.rglob("*.py"))
             if "pyplot" in p.read_text("utf-8") or "matplotlib.use(" in p.read_text("utf-8")]
    assert found == []
