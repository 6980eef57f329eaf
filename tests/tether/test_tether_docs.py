"""docs/tether.md states the node counts the solver and the CLI actually report."""

from __future__ import annotations

from pathlib import Path

import pytest

from gncbench.tether.geodesic import solve_geodesic

DOC = Path(__file__).resolve().parents[2] / "docs" / "tether.md"


@pytest.mark.slow
def test_doc_node_counts_match_the_solver_and_the_cli(run_cli):
    text = " ".join(DOC.read_text().split())
    default = solve_geodesic(1.0, 10.0, 1.0)
    cold = solve_geodesic(1.0, 10.0, 1.0, initial_guess="cold")
    for res in (default, cold):  # nodes = degree of the final polynomial + 1
        assert res.diagnostics.nodes == res.diagnostics.degrees[-1] + 1
    status, out, _ = run_cli("tether", "solve", "--l0", "1", "--lf", "10")
    assert status == 0
    line = (f"nodes = {default.diagnostics.nodes} (degree {default.diagnostics.degrees[-1]}, "
            f"guess {default.diagnostics.guess})")
    assert line in out
    assert f"`{line}`" in text  # the doc quotes what the CLI prints
    d, n = cold.diagnostics.degrees[-1], cold.diagnostics.nodes
    assert "cold start (`initial_guess=\"cold\"`, degrees " in text
    assert f"ends at degree {d} ({n} nodes)" in text
