"""Every number of README.md and docs/*.md is checked in context, or is of a stated
non-result kind, or is an input listed with its reason; what is neither is counted.

A page's numbers are the number tokens of its prose and tables (fenced code blocks and inline
code are commands and inputs, and left out). Each token must be

(a) **checked**: inside a capture group of a declared :class:`docs_commands.Number` of its
    page (``tests/test_docs_examples.py: SOURCES``, the README's result rows
    ``tests/test_readme_numbers.py: ROWS``), or written literally in such a pattern's label
    (``P >= 0.95`` in "keep P >= 0.95 at 23 of them"), or an input checked against the code's
    constant (:data:`INPUTS`);
(b) of a **non-result kind**, each recognised by a narrow pattern with its reason
    (:data:`KINDS`): references to the notes' equations, figures, tables and sections, a
    flight-condition label naming a design point of the code's grid, unit exponents, list
    ordinals, versions, the cited literature's report numbers and years, link targets;
(c) or else **uncovered**. :data:`KNOWN_GAPS` states, per page, how many uncovered numbers
    are left; the test asserts that count exactly (so the gap can only shrink, and the
    count is lowered with it) and prints the uncovered numbers with their lines::

        python -m pytest tests/test_docs_number_coverage.py -q -s -p no:cacheprovider

A number checked only by an ``expensive`` Source (the 1000-sample robustness runs, the
six-times-budget envelope designs: minutes each) is checked only when those run
(``GNCBENCH_DOCS_EXPENSIVE=1``), not in the slow suite; :data:`EXPENSIVE_ONLY` counts them per
page, asserted exactly as the gap is, and the same command prints them.
"""

from __future__ import annotations

import bisect
import functools
import itertools
import random
import re
from collections.abc import Callable
from dataclasses import dataclass

import pytest

import test_docs_examples as ex
import test_readme_numbers as rd
from docs_commands import DOCS, compiled, covered_spans, find_once, numbers_in

PAGES = {p.name: p for p in DOCS}

# one worker runs them all: the three tests of a page share its tokens, spans and kinds
# (computed once per process)
pytestmark = pytest.mark.xdist_group("docs-number-coverage")


# ------------------------------------------------------------------ tokens of a page

def _mask(text: str, pattern: str, flags: int = 0) -> str:
    """``text`` with the matches of ``pattern`` blanked (line breaks kept, offsets kept)."""
    return re.sub(pattern, lambda m: re.sub(r"[^\n]", " ", m.group(0)), text, flags=flags)


def _mask_indented(text: str) -> str:
    """Indented code blocks (4 spaces after a blank line: the equations of docs/tether.md)
    blanked."""
    lines = text.split("\n")
    out, inside = [], False
    for i, line in enumerate(lines):
        before = lines[i - 1] if i else ""
        if line.startswith("    ") and (inside or not before.strip()):
            inside = True
            out.append(" " * len(line))
            continue
        inside = inside and not line.strip()
        out.append(line)
    return "\n".join(out)


def prose(text: str) -> str:
    """The page with fenced and indented code blocks and inline code blanked (same
    offsets)."""
    text = _mask(text, r"^\s*```.*?^\s*```[^\n]*$", re.M | re.S)
    return _mask(_mask_indented(text), r"`[^`]*`")


# a number (a sentence's full stop is not its decimal point; the sign of "+-0.02" is "+-")
_TOKEN = re.compile(r"(?<![\w.+])[-+]?(?:\d+(?:\.\d+)?|\.\d+)(?:[eE][-+]?\d+)?"
                    r"(?:(?![\w])|(?=j(?![\w])))")  # 30.49 of the imaginary part 30.49j


@dataclass(frozen=True)
class Token:
    text: str
    start: int
    end: int
    line: int


def tokens(text: str) -> list[Token]:
    """The numbers of a page's prose and tables, with offsets in the raw page."""
    return list(_tokens(text))


@functools.cache
def _tokens(text: str) -> tuple[Token, ...]:
    """:func:`tokens` of ``text`` (computed once per text)."""
    masked = prose(text)
    return tuple(Token(m.group(0), m.start(), m.end(), text.count("\n", 0, m.start()) + 1)
                 for m in _TOKEN.finditer(masked))


@functools.cache
def _offsets(text: str) -> tuple[str, tuple[int, ...]]:
    """The whitespace-normalised text (as :func:`docs_commands.normalise`) and, for each of
    its characters, the offset in ``text`` (computed once per text)."""
    words = list(re.finditer(r"\S+", text))
    parts, offs = [], []
    for i, w in enumerate(words):
        if i:
            parts.append(" ")
            offs.append(w.start() - 1)
        parts.append(w.group(0))
        offs.extend(range(w.start(), w.end()))
    return "".join(parts), tuple(offs)


# ------------------------------------------------------------------ (a) checked spans

Span = tuple[int, int]


def _raw_spans(section_text: str, start: int, numbers) -> list[Span]:
    """The raw-page spans of the numbers of the declared patterns: their capture groups,
    and the numbers written literally in a pattern's label."""
    norm, offs = _offsets(section_text)
    out = []
    for n in numbers:
        for a, b in covered_spans(section_text, (n,)):
            out.append((start + offs[a], start + offs[b - 1] + 1))
        m = find_once(n.doc, norm, "page")
        groups = [m.span(i) for i in range(1, (m.lastindex or 0) + 1)]
        for tok, a, b in numbers_in(m.group(0)):
            a, b = a + m.start(), b + m.start()
            literal = compiled(r"(?<![\w\\])" + re.escape(re.escape(tok)) + r"(?![\w])"
                               ).search(n.doc)
            if literal and not any(s <= a and b <= e for s, e in groups):
                out.append((start + offs[a], start + offs[b - 1] + 1))
    return out


def _section_start(text: str, where) -> int:
    if where is None:
        return 0
    return text.index(where[0] if isinstance(where, tuple) else where)


def checked_spans(page: str, expensive: bool = True) -> list[Span]:
    """The spans of ``page`` that a declared Number checks against its command (with
    ``expensive=False``, only those of the Sources the suite runs without
    ``GNCBENCH_DOCS_EXPENSIVE=1``: not expensive, or checked against stored records)."""
    text = PAGES[page].read_text(encoding="utf-8")
    spans: list[Span] = []
    for src in ex.SOURCES:
        if src.page == page and (expensive or src.expensive is None or src.recorded):
            start = _section_start(text, src.where)
            spans += _raw_spans(ex._page_text(src), start, src.numbers)
    if page == "README.md":
        for label, numbers in rd.ROWS.items():
            cell, _ = rd._row(label)
            spans += _raw_spans(cell, text.index(cell), numbers)
    for inp in INPUTS.get(page, ()):
        m = find_once(inp.doc, text, page)
        spans += [m.span(i) for i in range(1, (m.lastindex or 0) + 1)]
    return spans


@dataclass(frozen=True)
class Input:
    """A number that is an input of the model or a definition, checked against the code:
    ``doc`` captures it on the raw page (once), ``value`` returns the code's values, compared
    at the page's digits."""

    doc: str
    value: Callable[[], tuple[float, ...]]
    reason: str


def _flap_limit() -> tuple[float, ...]:
    from gncbench.flutter.evaluation.fuzzy_diagnostics import FLAP_LIMIT_DEG

    return (FLAP_LIMIT_DEG,)


def _wing():
    from gncbench.flutter.model.wing import DEFAULT_ASSUMPTIONS, PUBLISHED

    return PUBLISHED, DEFAULT_ASSUMPTIONS


def _ranges() -> tuple[float, ...]:
    from gncbench.flutter.model import conditions as c

    return (c.MACH_MIN, c.MACH_MAX, c.Q_PSF_MAX, *c.SPEED_OF_SOUND_RANGE_FTPS)


def _r12_speed() -> tuple[float, ...]:
    from gncbench.flutter.model.conditions import R12

    return (R12.speed_of_sound_ftps,)


_R12 = Input(r"SF6 about \d+, R-12\s+about (\d+), R-134a", _r12_speed,
             "conditions.R12.speed_of_sound_ftps (the package's R-12 medium)")


def _chord_span_in() -> tuple[float, ...]:
    from gncbench.units import INCH

    pub, _ = _wing()
    return (pub.chord / INCH, pub.span / INCH)


def _wind_off_hz() -> tuple[float, ...]:
    """The uncoupled wind-off frequencies of the published masses and stiffnesses (static
    unbalance 0), then the measured ones."""
    import math

    pub, _ = _wing()
    return (math.sqrt(pub.stiffness_plunge / pub.mass) / (2 * math.pi),
            math.sqrt(pub.stiffness_pitch / pub.inertia_pitch) / (2 * math.pi),
            pub.freq_plunge_measured_hz, pub.freq_pitch_measured_hz)


def _mesh_and_table() -> tuple[float, ...]:
    from gncbench.flutter.model.aero_tables import TABLE_MACHS, TABLE_REDUCED_FREQUENCIES
    from gncbench.flutter.model.geometry import Mesh

    m = Mesh()
    return (m.n_chord, m.n_span, TABLE_MACHS[0], TABLE_MACHS[-1], len(TABLE_MACHS),
            TABLE_REDUCED_FREQUENCIES[0], TABLE_REDUCED_FREQUENCIES[-1],
            len(TABLE_REDUCED_FREQUENCIES))


def _waszak_figures() -> tuple[float, ...]:
    """The figures of Waszak's BACT model as the code cites them (NOTE_UNITS_SOURCE, quoted
    for their units only), then the published data the plant uses (PUBLISHED, in slug and
    slug ft^2)."""
    from gncbench.flutter.controllers.note_units import NOTE_UNITS_SOURCE
    from gncbench.units import SLUG, SLUG_FT2

    m = re.search(r"mass (\S+) slug, pitch inertia (\S+) slug ft\^2, lift slope per rad, "
                  r"flap limit \+-(\d+) deg", NOTE_UNITS_SOURCE)
    pub, _ = _wing()
    return (*(float(g) for g in m.groups()), pub.mass / SLUG, pub.inertia_pitch / SLUG_FT2)


def _flap_geometry() -> tuple[float, ...]:
    _, a = _wing()
    return (100 * (1 - a.flap_chord_fraction), 100 * a.flap_span_start, 100 * a.flap_span_end)


def _requires_python() -> tuple[float, ...]:
    import tomllib

    from docs_commands import ROOT

    spec = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["requires-python"]
    return (float(re.fullmatch(r">=\s*(\d+\.\d+)", spec).group(1)),)


def _tether_ranges() -> tuple[float, ...]:
    from gncbench.tether.dynamics import LENGTH_RANGE, ORBITS_RANGE, RATIO_RANGE
    from gncbench.tether.problem import TOL_RANGE

    return (*LENGTH_RANGE, 1 / RATIO_RANGE[0], RATIO_RANGE[1], *ORBITS_RANGE, *TOL_RANGE)


def _file_limits_mib() -> tuple[float, ...]:
    from gncbench.cli.fuzzy import CSV_MAX_BYTES
    from gncbench.flutter.model.wing_file import WING_FILE_MAX_BYTES
    from gncbench.fuzzy.fcl import FCL_FILE_MAX_BYTES
    from gncbench.fuzzy.model import MAX_RULES

    return (WING_FILE_MAX_BYTES / 2**20, FCL_FILE_MAX_BYTES / 2**20, CSV_MAX_BYTES / 2**20,
            MAX_RULES)


def _pool_restarts() -> int:
    from gncbench.sweep.backends import MAX_POOL_RESTARTS

    return MAX_POOL_RESTARTS


def _dask_allowed_failures() -> int:
    """Dask's default ``distributed.scheduler.allowed-failures`` (read from the installed
    distributed's default configuration file, without importing it)."""
    import importlib.util
    from pathlib import Path

    import yaml

    loc = Path(importlib.util.find_spec("distributed").submodule_search_locations[0])
    conf = yaml.safe_load((loc / "distributed.yaml").read_text(encoding="utf-8"))
    return conf["distributed"]["scheduler"]["allowed-failures"]


def _demo_states() -> int:
    from gncbench.sweep.demo import DEMO_STATES

    return DEMO_STATES


def _done_bitmap_mb() -> tuple[float, ...]:
    from gncbench.sweep.arguments import MAX_CASES
    from gncbench.sweep.store import IndexSet

    return (len(IndexSet(MAX_CASES)._bits) / 1e6, MAX_CASES / 1e6)


def _dask_default_port() -> int:
    """``Scheduler.default_port`` of the installed distributed (read from its source, without
    importing it)."""
    import importlib.util
    from pathlib import Path

    loc = Path(importlib.util.find_spec("distributed").submodule_search_locations[0])
    text = (loc / "scheduler.py").read_text(encoding="utf-8")
    return int(find_once(r"^    default_port = (\d+)$", text, "distributed").group(1))


def _perturbed_pair_probability() -> tuple[float, ...]:
    """The perturbed_pair example of docs/sweeps.md: zeta (c + U(a, b)) stays positive unless
    U < -c, i.e. P(unstable) = (-c - a) / (b - a); the page writes 1 - P as a fraction
    (numerator, denominator), the threshold -c in per cent and P as (-c - a)/(b - a)."""
    from fractions import Fraction

    text = PAGES["sweeps.md"].read_text(encoding="utf-8")
    c, a, b = (float(v) for v in find_once(
        r"zeta = case\[\"zeta\"\] \* \((\S+) \+ rng\.uniform\((\S+), (\S+)\)\)", text,
        "sweeps.md").groups())
    p_stable = Fraction(1) - Fraction(-c - a) / Fraction(b - a)
    return (p_stable.numerator, p_stable.denominator, -100.0 * c, -c - a, b - a)


def _connect_timeout() -> float:
    from gncbench.sweep.arguments import DEFAULT_CONNECT_TIMEOUT

    return DEFAULT_CONNECT_TIMEOUT


def _sweep_limits() -> tuple[float, ...]:
    from gncbench.sweep import arguments as a
    from gncbench.sweep.seeding import MAX_SEED

    assert MAX_SEED == 2**128 - 1  # the page writes it 2**128 - 1
    return (a.MAX_CASES, a.MAX_WORKERS, a.MAX_CONNECT_TIMEOUT, a.MAX_CHUNK)


def _sweep_engine() -> tuple[float, ...]:
    from gncbench.sweep.engine import TARGET_CHUNK_SECONDS

    return (TARGET_CHUNK_SECONDS,)


def _fuzzy_limits() -> tuple[float, ...]:
    from gncbench.fuzzy.fcl import MAX_NESTING
    from gncbench.fuzzy.model import DEFAULT_SAMPLES, MAX_RULES

    return (DEFAULT_SAMPLES, MAX_NESTING, MAX_RULES)


def _in_test(path: str, *patterns: str) -> tuple[float, ...]:
    """Numbers written in a test file (group 1 of each pattern, matched once): the
    tolerances and settings the page states as the tests'."""
    from docs_commands import ROOT

    text = (ROOT / "tests" / path).read_text(encoding="utf-8")
    out = []
    for pat in patterns:
        found = re.findall(pat, text, re.M)
        assert len(found) == 1, (path, pat, found)
        out.append(float(found[0].replace("_", "")))
    return tuple(out)


def _sampled_error() -> tuple[float, ...]:
    """The sampled mode's error test (tests/fuzzy/test_fuzzy_engine.py): the output range its
    h assumes, its inputs, its sample counts and its bound, then that range again and the
    bound at the default samples on it."""
    from gncbench.fuzzy.model import DEFAULT_SAMPLES

    f = "fuzzy/test_fuzzy_engine.py"
    lo, hi, n_in, c = _in_test(f, r"for n in \((\d+), \d+, \d+, \d+\):",
                               r"for n in \(\d+, \d+, \d+, (\d+)\):",
                               r"x = rng\.uniform\(-1, 1, \((\d+), 2\)\) \* \[0\.012",
                               r"assert np\.all\(errs <= (\S+) \* h\*\*2\)")
    (width,) = _in_test(f, r"h = (\S+) / \(np\.array\(\[101")
    return (width, n_in, lo, hi, c, width, c * width / (DEFAULT_SAMPLES - 1) ** 2)


_ENG = "fuzzy/test_fuzzy_engine.py"


def _fuzzy_library_costs_ms() -> tuple[float, ...]:
    """The fastest (scikit-fuzzy, us) and slowest (simpful, ms) per-evaluation times of the
    Performance table of docs/fuzzy.md, in ms."""
    text = PAGES["fuzzy.md"].read_text(encoding="utf-8")
    sk = find_once(r"^\| scikit-fuzzy [^|]*\| ([\d.]+)-[\d.]+ us \|", text, "fuzzy.md").group(1)
    sp = find_once(r"^\| simpful, [^|]*\| [\d.]+-([\d.]+) ms \|", text, "fuzzy.md").group(1)
    return (float(sk) / 1e3, float(sp))


def _numpy_major() -> tuple[float, ...]:
    import numpy

    return (float(numpy.__version__.split(".")[0]),)


def _shipped_rules() -> tuple[float, ...]:
    from docs_commands import ROOT
    from gncbench.fuzzy import read_fcl

    counts = {len(read_fcl(ROOT / "src" / "gncbench" / "data" / f"fuzzy_{name}.fcl").rules)
              for name in ("maxq", "envelope")}
    assert len(counts) == 1, counts
    return tuple(counts)


def _uncertainty(name: str) -> Callable[[], tuple[float, ...]]:
    def get() -> tuple[float, ...]:
        from gncbench.flutter.studies.robustness.uncertainty import UncertaintyModel

        r = getattr(UncertaintyModel(), name)
        f = 100.0 if r.kind == "relative" else 1.0
        return (r.low * f, r.high * f)
    return get


_UNCERTAIN = ("plunge_frequency", "pitch_frequency", "damping_plunge", "damping_pitch",
              "lift_curve_slope", "aerodynamic_centre", "flap_effectiveness", "lag_amplitude",
              "actuator_frequency", "actuator_damping")

def _tether_consts() -> dict[str, float]:
    from gncbench.tether import _elimination, _newton, dynamics, geodesic, guesses, laws, problem

    return {"START_DEGREE": guesses.START_DEGREE, "COARSE_TOL": geodesic.COARSE_TOL,
            "DEGREE_GROWTH": geodesic.DEGREE_GROWTH, "MAX_BROYDEN": _newton.MAX_BROYDEN,
            "CHORD_CONTRACTION": _newton.CHORD_CONTRACTION,
            "ELIMINATE_FROM_DEGREE": _elimination.ELIMINATE_FROM_DEGREE,
            "WARM_DEGREE": guesses.WARM_DEGREE, "DEFAULT_TOL": problem.DEFAULT_TOL,
            "GRAVITY_GRADIENT": dynamics.GRAVITY_GRADIENT,
            "DEFAULT_OMEGA_N": laws.DEFAULT_OMEGA_N}


def _tether_newton():
    from gncbench.tether import _newton

    return _newton


def _tether_validate():
    from gncbench.tether import validate

    return validate


def _newton_sizes() -> tuple[float, ...]:
    """The degrees and Newton matrix sizes test_newton_matrix_sizes_at_degrees_54_and_16
    asserts (the factorised LU's shape): degree 54 reduced and full, then degree 16."""
    f, name = "tether/test_tether_spectral.py", "test_newton_matrix_sizes_at_degrees_54_and_16"
    n54, full54, red54, n16, red16 = _in_test_function(
        f, name, r"in \(\((\d+), \d+, \d+\), \(\d+, \d+, \d+\)\)",
        r"in \(\(\d+, (\d+), \d+\), \(\d+, \d+, \d+\)\)",
        r"in \(\(\d+, \d+, (\d+)\), \(\d+, \d+, \d+\)\)",
        r"in \(\(\d+, \d+, \d+\), \((\d+), \d+, \d+\)\)",
        r"in \(\(\d+, \d+, \d+\), \(\d+, \d+, (\d+)\)\)")
    return (n54, red54, red54, full54, full54, red16, red16, n16)


def _in_test_function(path: str, name: str, *patterns: str) -> tuple[float, ...]:
    """Numbers written in one test function (group 1 of each pattern, matched once in its
    source): the tolerances and settings tether.md's validation table states as the test's."""
    import ast

    from docs_commands import ROOT

    src = (ROOT / "tests" / path).read_text(encoding="utf-8")
    fn = next(n for n in ast.parse(src).body
              if isinstance(n, ast.FunctionDef) and n.name == name)
    first = min([fn.lineno, *(d.lineno for d in fn.decorator_list)])
    body = "\n".join(src.splitlines()[first - 1:fn.end_lineno])  # with its decorators
    out = []
    for pat in patterns:
        found = [m.group(1) or m.group(m.lastindex) for m in re.finditer(pat, body, re.M)]
        assert len(found) == 1, (name, pat, found)
        out.append(float(found[0]))
    return tuple(out)


def _mirror_tolerances() -> tuple[float, ...]:
    """The smallest and largest tolerance of the mirror-image test."""
    import ast

    from docs_commands import ROOT

    src = (ROOT / "tests" / "tether" / "test_tether_geodesic.py").read_text(encoding="utf-8")
    fn = next(n for n in ast.parse(src).body if isinstance(n, ast.FunctionDef)
              and n.name == "test_deployment_and_retrieval_are_mirror_images")
    tols = [float(v) for v in re.findall(r"\b(?:rel|atol|rtol)=([\d.e-]+)",
                                          ast.get_source_segment(src, fn))]
    return (min(tols), max(tols))


_GEO = "tether/test_tether_geodesic.py"
_TETHER_TESTS = (
    Input(r"\| second library: `solve_bvp` on the same BVP \| tau_f and J agree to (\S+) \|",
          lambda: _in_test_function(_GEO, "test_second_library_agrees",
                                    r"note_deploy\.tau_f, rel=(\S+)\)"),
          "test_second_library_agrees's tolerance"),
    Input(r"\| mirror symmetry and re-simulation for random ratio (\S+)-(\S+), (\S+)-(\S+) orbits "
          r"\| J, tau_f to (\S+); theta\(t_f\) <= (\S+) \|",
          lambda: _in_test_function("tether/test_tether_realtime_ocp.py",
                                    "test_mirror_symmetry_and_resimulation_property",
                                    r"st\.floats\((\S+), \S+\), st",
                                    r"st\.floats\(\S+, (\S+)\), st",
                                    r"st\.floats\(\S+, \S+\), st\.floats\((\S+),",
                                    r"st\.floats\(\S+, \S+\), st\.floats\(\S+, (\S+)\)\)",
                                    r"ret\.J == pytest\.approx\(dep\.J, rel=(\S+)\)",
                                    r"abs\(sim\.theta_end\) <= (\S+) and"),
          "test_mirror_symmetry_and_resimulation_property's ranges and tolerances"),
    Input(r"\| tolerance refinement \| J error <= tol and decreasing; (\S+) at tol (\S+) \|",
          lambda: _in_test_function(_GEO, "test_convergence_under_tolerance_refinement",
                                    r"assert errs\[-1\] < (\S+)$",
                                    r"tols = \(\S+, \S+, \S+, ([^)]+)\)"),
          "test_convergence_under_tolerance_refinement"),
    Input(r"\| ratio (\S+) for l0 = (\S+), (\d+) \|",
          lambda: _in_test_function(_GEO, "test_J_scales_with_l0_squared",
                                    r"b\.J / a\.J == pytest\.approx\((\S+), rel",
                                    r"a = solve_geodesic\((\S+), ", r"b = solve_geodesic\((\S+), "),
          "test_J_scales_with_l0_squared's lengths and ratio"),
    Input(r"\| deployment/retrieval mirror images \| tau_f, J and the states to (\S+), the "
          r"costates and the tension history to (\S+) \|", _mirror_tolerances,
          "test_deployment_and_retrieval_are_mirror_images's tolerances"),
    Input(r"\| boundary conditions and duration \| residual < (\S+), t\*_f exact to (\S+) \|",
          lambda: _in_test_function(_GEO, "test_boundary_conditions_and_duration",
                                    r"0\.0, atol=(\S+)\)",
                                    r"r\.t_f == pytest\.approx\(2 \* math\.pi \* orbits, "
                                    r"rel=(\S+)\)"),
          "test_boundary_conditions_and_duration's tolerances"),
    Input(r"\| extremes to (\S+) \|",
          lambda: _in_test_function(_GEO, "test_tension_history_is_eq1a_with_the_trajectory",
                                    r"r\.tension_min, rel=(\S+)\)"),
          "test_tension_history_is_eq1a_with_the_trajectory's tolerance"),
)


def _tc(*names: str) -> Callable[[], tuple[float, ...]]:
    return lambda: tuple(_tether_consts()[n] for n in names)


def _fd(*names: str) -> Callable[[], tuple[float, ...]]:
    """Constants of gncbench.flutter.controllers.fuzzy.design (and its observer and law)."""
    def get() -> tuple[float, ...]:
        import math

        from gncbench.flutter.controllers.fuzzy import controller, design, observer

        b = design.BOUNDS
        extra = {"omega_f": (math.exp(b[0][0]), math.exp(b[0][1])), "zeta_f": b[1],
                 "g": (math.exp(b[2][0]), math.exp(b[2][1])),
                 "k_min": (math.exp(b[4][0]), math.exp(b[4][1])),
                 "NOTE_GAINS": (controller.NOTE_GAINS.k1, controller.NOTE_GAINS.k2,
                                controller.NOTE_GAINS.k3, controller.NOTE_GAINS.k4),
                 "ENVELOPE_BUDGET": (design.ENVELOPE_BUDGET.popsize,
                                     design.ENVELOPE_BUDGET.maxiter,
                                     design.ENVELOPE_BUDGET.nm_maxiter),
                 "OBSERVER_SPEED_FACTOR": (observer.OBSERVER_SPEED_FACTOR,),
                 "OBSERVER_MIN_DAMPING": (observer.OBSERVER_MIN_DAMPING,)}
        out: list[float] = []
        for n in names:
            value = extra[n] if n in extra else getattr(design, n)
            out += list(value) if isinstance(value, tuple) else [value]
        return tuple(out)
    return get


def _maxq_constraints() -> tuple[float, ...]:
    """The max-q design's constraints C1-C5 as docs/flutter_fuzzy.md states them."""
    from gncbench.flutter.controllers import law
    from gncbench.flutter.controllers.fuzzy import design
    from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S
    from gncbench.flutter.evaluation.fuzzy_diagnostics import RK4_REAL_AXIS_BOUND

    h_ms = 1e3 * RK4_MAX_STEP_S
    return (design.SEARCH_GAINS, -design.COMPENSATOR_MARGIN, -design.COMPENSATOR_MARGIN,
            design.DENSE_GAINS, design.MAXQ_MIN_INFLUENCE, h_ms, RK4_REAL_AXIS_BOUND,
            law.INITIAL_PITCH_DEG, design.PEAK_COMMAND_DESIGN_DEG, design.FLAP_LIMIT_DEG, h_ms,
            h_ms / 2)


def _fuzzy_sweep_defs() -> tuple[float, ...]:
    """The settings of fuzzy_sweep.sweep as the evaluation section states them."""
    import inspect

    from gncbench.flutter.analysis.simulate import DrydenGust
    from gncbench.flutter.controllers import law
    from gncbench.flutter.evaluation import fuzzy_sweep as fs
    from gncbench.units import FT

    n_frozen = inspect.signature(fs.sweep).parameters["n_frozen"].default
    g = DrydenGust()
    return (n_frozen, fs.DECAY_CHECK_SECONDS, law.INITIAL_PITCH_DEG,
            law.INITIAL_RESPONSE_SECONDS, 1e3 * law.INITIAL_RESPONSE_DT, g.sigma_mps / FT,
            g.scale_length_m / FT, law.TURBULENCE_SIM_SECONDS, fs.TURBULENCE_BURN_IN_S)


def _claims_consts(*names: str) -> Callable[[], tuple[float, ...]]:
    """Constants the fuzzy claims and checks are judged with."""
    def get() -> tuple[float, ...]:
        from gncbench.flutter.controllers import law
        from gncbench.flutter.controllers.fuzzy import design, tuning
        from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S
        from gncbench.flutter.evaluation.fuzzy_diagnostics import INFLUENCE_MIN
        from gncbench.flutter.studies.fuzzy import RESEMBLANCE_FACTOR

        v = {"K4": design.K4_NOTE, "R": INFLUENCE_MIN, "decay": tuning.REQUIRED_DECAY_RATE,
             "resemblance": RESEMBLANCE_FACTOR, "pitch": law.INITIAL_PITCH_DEG,
             "h_ms": 1e3 * RK4_MAX_STEP_S, "half_h_ms": 5e2 * RK4_MAX_STEP_S,
             "dense": design.DENSE_GAINS, "margin": -design.ENVELOPE_MARGIN}
        return tuple(v[n] for n in names)
    return get


def _diagnostic_gains() -> tuple[float, ...]:
    """The frozen gains of diagnose: its default (controller.FROZEN_GRID), the sweep's too."""
    import inspect

    from gncbench.flutter.controllers.fuzzy.controller import FROZEN_GRID
    from gncbench.flutter.evaluation import fuzzy_diagnostics, fuzzy_sweep

    diag = inspect.signature(fuzzy_diagnostics.diagnose).parameters["n_frozen"].default
    sweep = inspect.signature(fuzzy_sweep.sweep).parameters["n_frozen"].default
    assert diag == sweep == FROZEN_GRID, (diag, sweep, FROZEN_GRID)
    return (FROZEN_GRID,)


def _plant_order() -> int:
    """The plant's states with the default lag count (rfa.DEFAULT_LAGS)."""
    from gncbench.flutter.model.plant import state_names
    from gncbench.flutter.model.rfa import DEFAULT_LAGS

    return len(state_names(DEFAULT_LAGS))


def _steps_ms() -> tuple[float, ...]:
    """The simulation table of docs/flutter_fuzzy.md: per row its settings (pitch step,
    windows in s, sampling and RK4 step in ms)."""
    from gncbench.flutter.controllers import law
    from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S
    from gncbench.flutter.evaluation import fuzzy_sweep as fs

    return (law.INITIAL_PITCH_DEG, law.INITIAL_RESPONSE_SECONDS, 1e3 * law.INITIAL_RESPONSE_DT,
            1e3 * RK4_MAX_STEP_S, fs.DECAY_CHECK_SECONDS, 1e3 * fs.DECAY_DT_S,
            1e3 * fs.DECAY_MAX_STEP_S, fs.TURBULENCE_BURN_IN_S, law.TURBULENCE_SIM_SECONDS,
            1e3 * law.TURBULENCE_SIM_DT, 1e3 * fs.TURBULENCE_MAX_STEP_S)


def _diag_w_range() -> tuple[float, ...]:
    from gncbench.flutter.evaluation import fuzzy_diagnostics as fd

    return fd._W_RANGE


def _dg(*names: str) -> Callable[[], tuple[float, ...]]:
    """Constants of gncbench.flutter.evaluation.fuzzy_diagnostics."""
    def get() -> tuple[float, ...]:
        from gncbench.flutter.evaluation import fuzzy_diagnostics as fd

        return tuple(float(getattr(fd, n)) for n in names)
    return get


def _disk_margin_meaning() -> tuple[float, ...]:
    """What the disk-margin floor tolerates (balanced disk: gain factors (1 - a/2)/(1 + a/2)
    to its inverse, phase 2 atan(a/2)), and the decibels of the influence floor."""
    import math

    (a,), (r,) = _dg("DISK_MARGIN_MIN")(), _dg("INFLUENCE_MIN")()
    hi = (1 + a / 2) / (1 - a / 2)
    return (a, 1 / hi, hi, 20 * math.log10(hi), math.degrees(2 * math.atan(a / 2)), r,
            20 * math.log10(r))


# -- docs/flutter_fuzzy.md: the settings and tolerances of the fuzzy tests, and definitions

_FC = "flutter/controllers/test_flutter_fuzzy_controller.py"


def _fc(name: str, *patterns: str) -> Callable[[], tuple[float, ...]]:
    """Numbers written in one test function of tests/flutter/controllers/
    test_flutter_fuzzy_controller.py."""
    return lambda: _in_test_function(_FC, name, *patterns)


def _kfuzz_top() -> tuple[float, ...]:
    """The top of the Kfuzz output range of both shipped designs (their centres equally
    spaced)."""
    import numpy as np

    from gncbench.flutter.controllers.fuzzy.tuning import DESIGNS, shipped_design

    tops = set()
    for name in DESIGNS:
        k = np.array(shipped_design(name).params.k_centres)
        assert np.allclose(np.diff(k), np.diff(k)[0], rtol=1e-9), (name, k)
        tops.add(float(k[-1]))
    assert len(tops) == 1, tops
    return tuple(tops)


def _placeholder_scales() -> tuple[float, ...]:
    """The placeholder scales of Table1Parameters(): the pitch scale (deg), and the pitch-rate
    scale 2 pi f a read as an amplitude a (deg) at f = 5 Hz and as a frequency f (Hz) at
    a = 1 deg (each checked given the page's other)."""
    import math

    from gncbench.flutter.controllers.fuzzy import rules

    rate = math.degrees(rules._X4_SCALE) / (2 * math.pi)  # a f, deg/s per (rad/s of 2 pi)
    return (math.degrees(rules._X2_SCALE), rate / 5.0, rate / 1.0)


def _note_scan() -> tuple[float, ...]:
    """The frozen gains of test_note_gains_do_not_stabilise_the_design_point: their count and
    range (np.logspace)."""
    a, b, n = _fc("test_note_gains_do_not_stabilise_the_design_point",
                  r"ks = np\.logspace\((\S+), \S+, \S+\)", r"ks = np\.logspace\(\S+, (\S+), \S+\)",
                  r"ks = np\.logspace\(\S+, \S+, (\S+)\)")()
    return (n, 10.0**a, 10.0**b)


def _parametrisation() -> tuple[float, ...]:
    """K1 / (zeta_f omega_f) of design.gains_from_vector, and the Kfuzz at which g is the
    rate gain |K3| K1 Kfuzz^K4 (at a sample vector; K2 = omega_f^2 asserted)."""
    import math

    from gncbench.flutter.controllers.fuzzy.design import gains_from_vector

    wf, zf, g = 30.0, 0.4, 0.2
    gains, _ = gains_from_vector((math.log(wf), zf, math.log(g), -1.0, math.log(0.5)))
    assert math.isclose(gains.k2, wf**2, rel_tol=1e-12) and gains.k3 < 0
    return (gains.k1 / (zf * wf), (gains.k1 * abs(gains.k3) / g) ** (1.0 / gains.k4))


def _membership_start() -> tuple[float, ...]:
    """The disturbance of design.scale_memberships and the constant Kfuzz its fixed point
    starts from (read from its source)."""
    import inspect

    from gncbench.flutter.controllers import law
    from gncbench.flutter.controllers.fuzzy import design

    src = inspect.getsource(design.scale_memberships)
    assert "z0[1] = math.radians(INITIAL_PITCH_DEG)" in src
    start = find_once(r"ctrl: FuzzyController = FuzzyController\(obs, ctrl_gains, "
                      r"ConstantKfuzz\((\S+)\), \(kmin, 1\.0\)\)", src, "scale_memberships")
    return (law.INITIAL_PITCH_DEG, float(start.group(1)))


def _shipped_k3_sign() -> tuple[float, ...]:
    """0 when both shipped designs have K3 < 0, else the largest K3 (s^2)."""
    from gncbench.flutter.controllers.fuzzy.tuning import DESIGNS, shipped_design

    k3 = max(shipped_design(name).gains.k3 for name in DESIGNS)
    return (0.0,) if k3 < 0 else (k3,)


def _envelope_budget_cost() -> tuple[float, ...]:
    """The envelope budget's bound on the evaluations, the eigenvalue problems per evaluation
    (search gains x points) and their order (plant + observer + x9, x10)."""
    from gncbench.flutter.controllers.fuzzy import design

    n = _plant_order()
    return (design.ENVELOPE_BUDGET.evaluations, design.ENVELOPE_SEARCH_GAINS * _n_points(),
            n + n + 2)


def _k_min_top() -> tuple[float, ...]:
    """The top of the k_min box (design.BOUNDS), where the shipped envelope design's k_min
    sits."""
    import math

    from gncbench.flutter.controllers.fuzzy import design
    from gncbench.flutter.controllers.fuzzy.tuning import shipped_design

    top = math.exp(design.BOUNDS[4][1])
    assert math.isclose(shipped_design("envelope").params.k_centres[0], top, rel_tol=1e-9)
    return (top,)


def _solve_ivp_check() -> tuple[float, ...]:
    """test_nonlinear_simulation_matches_solve_ivp: DOP853's tolerances, the window, the
    disturbance, the step, the bounds and the quarter-step ratio, and the step again."""
    from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S

    name = "test_nonlinear_simulation_matches_solve_ivp"
    rtol, atol, t_end = _fc(name, r'method="DOP853", rtol=(\S+),$', r"atol=(\S+), t_eval",
                            r"t_end = (\S+)$")()
    (pitch,) = _fc("_z0", r"z\[1\] = math\.radians\((\S+)\)")()
    bounds = _fc(name, *(r"\(\(0, (\S+)\), \(1,", r"\(1, (\S+)\), \(2,", r"\(2, (\S+)\), \(3,",
                         r"\(3, (\S+)\), \(4,", r"\(4, (\S+)\)\):"))()
    state, kfuzz, ratio = _fc(name, r"assert zerr\.max\(\) < (\S+)$",
                              r"k_ref\)\.max\(\) < (\S+)$", r"assert e1 / e4 > (\S+), ")()
    from docs_commands import ROOT

    assert "sim = sims[RK4_MAX_STEP_S]" in (ROOT / "tests" / _FC).read_text(encoding="utf-8")
    h_ms = 1e3 * RK4_MAX_STEP_S
    return (rtol, atol, t_end, pitch, h_ms, *bounds, state, kfuzz, ratio, h_ms)


def _turbulence_ivp_check() -> tuple[float, ...]:
    """test_nonlinear_turbulence_matches_solve_ivp: the window (dt x steps), the step
    (TURBULENCE_MAX_STEP_S) and its bounds."""
    from gncbench.flutter.evaluation.fuzzy_sweep import TURBULENCE_MAX_STEP_S

    name = "test_nonlinear_turbulence_matches_solve_ivp"
    dt, n, pitch, state = _fc(name, r"dt, nst = (\S+), \S+$", r"dt, nst = \S+, (\S+)$",
                              r"err\[:2\]\.max\(\) < (\S+) and",
                              r"err\[:n - 2\]\.max\(\) < (\S+), err")()
    return (dt * n, 1e3 * TURBULENCE_MAX_STEP_S, pitch, state)


def _table1_vector_length() -> tuple[float, ...]:
    from gncbench.flutter.controllers.fuzzy.rules import Table1Parameters

    return (len(Table1Parameters().to_vector()),)


def _six_times_budget() -> tuple[float, ...]:
    """The bound on the evaluations of the budget of the six-times-budget commands."""
    from gncbench.flutter.controllers.fuzzy.design import DesignBudget

    return (DesignBudget(popsize=10, maxiter=30, nm_maxiter=200).evaluations,)


def _x2hat_universe_limit() -> tuple[float, ...]:
    """The n of pi/n, the largest accepted x2hat universe (tuning.X2HAT_UNIVERSE_MAX_RAD)."""
    import math

    from gncbench.flutter.controllers.fuzzy.tuning import X2HAT_UNIVERSE_MAX_RAD

    return (math.pi / X2HAT_UNIVERSE_MAX_RAD,)


def _observer_speed_sample() -> tuple[float, ...]:
    """The stored classification of docs/examples/fuzzy_observer_speed.py
    (tests/data/fuzzy_observer_speed.json, re-checked in part by
    tests/test_docs_stored_designs.py): the sample size, the stable loops (the same with both
    speed factors: separation), none of them with a stable compensator at 2, and how many at
    1.5; then the two speed factors."""
    import json

    from docs_commands import ROOT

    doc = json.loads((ROOT / "tests" / "data" / "fuzzy_observer_speed.json").read_text())
    by = doc["speed_factors"]
    assert by["2.0"]["stable_loop"] == by["1.5"]["stable_loop"] and not by["2.0"][
        "stable_compensator"]
    return (doc["samples"], len(by["1.5"]["stable_loop"]), 2.0, 1.5,
            len(by["1.5"]["stable_compensator"]))


def _degenerate_case() -> tuple[float, ...]:
    """The degenerate design's values as test_degenerate_design_is_visible_at_a_glance pins
    them (each to half a unit of the page's last digit): max-q real part, compensator real
    part, disk margin, peak command, saturated fraction (in %), tracking ratio, checks passed
    and checks."""
    f = "flutter/evaluation/test_flutter_fuzzy_diagnostics.py"
    name = "test_degenerate_design_is_visible_at_a_glance"
    v = _in_test_function(f, name, *(rf'c\["{k}"\]\.value == pytest\.approx\((\S+), abs=' for k in
                                     ("max_q_stable", "compensator_stable", "disk_margin_max_q",
                                      "peak_command", "saturation_x2hat_disturbance",
                                      "tracking_x2hat_disturbance")),
                          r"assert sum\(x\.passed for x in d\.checks\) == (\d+) ",
                          r"and len\(d\.checks\) == (\d+)$")
    return (*v[:4], 100 * v[4], *v[5:])


def _robustness_cli() -> dict[str, tuple[float, ...]]:
    """The robustness command's defaults (its parser), its sample limit, the Wilson
    half-width of the default at P = 0.5 and 95 %, and the worst-case default."""
    from gncbench.cli.main import build_parser
    from gncbench.flutter.studies.robustness.results import DEFAULT_N_WORST
    from gncbench.flutter.studies.robustness.study import MAX_SAMPLES
    from gncbench.sweep import wilson_interval

    args = build_parser().parse_args(["flutter", "robustness"])
    est = wilson_interval(args.samples // 2, args.samples, confidence=0.95)
    assert args.worst == DEFAULT_N_WORST
    return {"samples": (1, MAX_SAMPLES, args.samples, 100 * (est.high - est.low) / 2, 95),
            "worst": (args.worst,)}


_ROB_SAMPLES = Input(r"`--samples N`: (1) to (10 000 000) \(default (\d+): Wilson half-width <= "
                     r"(\d+) % at (\d+) %\)", lambda: _robustness_cli()["samples"],
                     "MAX_SAMPLES, the parser's default and its Wilson half-width")
_ROB_WORST = Input(r"`--worst K`: worst cases per controller, (\d+) to (\d+) \(default (\d+)\)",
                   lambda: (*_robustness_worst_limits(), *_robustness_cli()["worst"]),
                   "the limits the command's error states for --worst 101, DEFAULT_N_WORST")


def _robustness_worst_limits() -> tuple[float, ...]:
    """The ``--worst`` range as the robustness command's error for ``--worst 101`` states it
    (checked before any work starts)."""
    from gncbench.cli.main import build_parser
    from gncbench.errors import InputError

    args = build_parser().parse_args(["flutter", "robustness", "--worst", "101"])
    with pytest.raises(InputError) as err:
        args.func(args)
    m = re.fullmatch(r"an integer (\d+) <= --worst <= (\d+)", err.value.allowed)
    assert err.value.parameter == "--worst" and m, err.value
    return tuple(float(g) for g in m.groups())


def _robustness_filter_default() -> tuple[float, ...]:
    """``--match-flutter-data`` without a value (the parser's constant), and
    FlutterDataFilter's default tolerance in per cent (the two must agree)."""
    from gncbench.cli.main import build_parser
    from gncbench.flutter.studies.robustness.data_filter import FlutterDataFilter

    const = build_parser().parse_args(["flutter", "robustness",
                                       "--match-flutter-data"]).match_flutter_data
    assert const == FlutterDataFilter().tolerance
    return (const, 100 * FlutterDataFilter().tolerance)


def _robustness_consts() -> dict[str, tuple[float, ...]]:
    """MAX_SAMPLES; the standard error 1/sqrt(n) of a Spearman correlation near 0 at
    n = SENSITIVITY_SAMPLES; the report section's sample counts."""
    from gncbench.flutter.studies.robustness.results import SENSITIVITY_SAMPLES
    from gncbench.flutter.studies.robustness.study import MAX_SAMPLES
    from gncbench.report import flutter_robustness_section as rs

    return {"max": (MAX_SAMPLES,), "se": (SENSITIVITY_SAMPLES ** -0.5,),
            "report": (rs.FULL_SAMPLES, rs.QUICK_SAMPLES, rs.CONDITIONED_SAMPLES[1],
                       rs.CONDITIONED_SAMPLES[0])}


def _reason(name: str, pattern: str) -> Callable[[], tuple[float, ...]]:
    """The numbers of UncertaintyModel().<name>.reason (the reason the JSON document prints
    with the range) that ``pattern`` captures: the table's reason column states them."""
    def get() -> tuple[float, ...]:
        from gncbench.flutter.studies.robustness.uncertainty import UncertaintyModel

        m = re.search(pattern, getattr(UncertaintyModel(), name).reason)
        assert m, (name, pattern)
        return tuple(float(g) for g in m.groups())
    return get


_FG_TEST = "flutter/analysis/test_flutter_frozen_gain_exact.py"
_ROB_TEST = "flutter/studies/test_flutter_robustness.py"


def _ft(*patterns: str) -> Callable[[], tuple[float, ...]]:
    return lambda: _in_test(_FG_TEST, *patterns)


_FG_GRID = r"^GRID = (\d+)$"
_ROB_HEADER = (r"\| controller \| stable on the nominal plant \| of these with lower bound of "
               r"P\(stable\) >= (\S+) \|")
_ROB_STATED = (
    Input(r"keep P\(stable\) >= (\S+) \(lower Wilson bound\) under the errors",
          lambda: (ex.P_ROBUST,), "the threshold the tables' counts are checked with"),
    Input(r"over all 24 points\.\s+" + _ROB_HEADER, lambda: (ex.P_ROBUST,),
          "the threshold the table's column is checked with"),
    Input(r"--match-flutter-data --no-progress --json\s+```\s+" + _ROB_HEADER,
          lambda: (ex.P_ROBUST,), "the threshold the table's column is checked with"),
    Input(r"section-slope measurements spread by a few per cent to about (\d+) % \|",
          _reason("lift_curve_slope", r"to about (\d+) %"), "UncertaintyModel's reason"),
    Input(r"thickness and viscous effects move a section's centre by about (\S+) c \|",
          _reason("aerodynamic_centre", r"by about (\S+) c$"), "UncertaintyModel's reason"),
    Input(r"overestimates real flap loads \(gap, boundary layer\) by (\d+)-(\d+) %;",
          _reason("flap_effectiveness", r"\(gap, boundary layer\) by (\d+)-(\d+) %"),
          "UncertaintyModel's reason"),
    Input(r"oscillating-wing measurements differ by (\d+)-(\d+) % in the out-of-phase",
          _reason("lag_amplitude", r"differs by (\d+)-(\d+) % in the out-of-phase"),
          "UncertaintyModel's reason"),
    Input(r"0 < TOL <= 1, (\S+) without a value\)[\s\S]*?The default (\d+) %\s+bounds",
          _robustness_filter_default, "the parser's --match-flutter-data constant"),
    Input(r"the accepted wings all\s+flutter within (\d+) % of the measured pressures",
          lambda: _robustness_filter_default()[1:],
          "the conditioned run's tolerance: --match-flutter-data without a value"),
    Input(r"`simulate\.closed_loop_matrices` to (\S+) relative \(tested\)",
          _ft(r"assert np\.abs\(fam\.a\(k\) - ref\)\.max\(\) <= (\S+) \* scale"),
          "test_rank_one_form_is_the_assembled_loop_to_rounding's tolerance"),
    Input(r"one to one to (\S+) relative, a wrong residue set",
          _ft(r"assert cost\[rows, cols\]\.max\(\) <= (\S+) \* scale"),
          "test_secular_spectra_are_the_eigenvalues's tolerance"),
    Input(r"\(`worst_real_part`\) to (\S+) at the 24 design points",
          _ft(r"assert j\.worst_real_part == pytest\.approx\(val, rel=(\S+), abs=\1\)"),
          "_judge_matches_eigvals_path's tolerance"),
    Input(r"against (\d+)-gain grids on random eighth-order",
          _ft(r"_assert_agrees_with_grid\(_random_family\(seed\), (\d+)\)"),
          "test_random_families_agree_with_a_dense_grid's grid"),
    Input(r"families; against (\d+)-gain grids on the nominal plant at the 24 points, with the "
          r"shipped\s+controller, with `K3` scaled by (\S+), (\S+) and (\S+), and",
          _ft(_FG_GRID, r'parametrize\("scale", \[(\S+), \S+, \S+\]\)',
              r'parametrize\("scale", \[\S+, (\S+), \S+\]\)',
              r'parametrize\("scale", \[\S+, \S+, (\S+)\]\)'),
          "the grid and K3 scales of the nominal-plant tests"),
    Input(r"and against (\d+)-gain grids on (\d+) perturbed samples of the study",
          _ft(_FG_GRID, r'parametrize\("first", range\(0, (\d+), 10\)\)'),
          "test_twenty_perturbed_samples_agree_with_the_401_gain_grid's grid and samples"),
    Input(r"its exact verdicts agree with\s+(\d+)-gain grids \(above\)", _ft(_FG_GRID),
          "the frozen-gain tests' grid"),
    Input(r"the largest real parts agree to (\S+),",
          lambda: _in_test(_ROB_TEST, r"assert e\.nominal_max_real_eig == "
                           r"pytest\.approx\(p\.max_real_eig, abs=(\S+)\)"),
          "test_zero_width_uncertainty_reproduces_the_nominal_verdicts's tolerance"),
    Input(r"at every design point farther than (\S+) psf from the boundary",
          lambda: _in_test(_ROB_TEST, r"abs\(pt\.q_psf - qf\) > (\S+):"),
          "test_open_loop_verdicts_match_the_flutter_boundary_solver's margin"),
    Input(r"a test asserts the failure within (\d+) s\)",
          lambda: _in_test(_ROB_TEST, r"assert time\.perf_counter\(\) - t0 < (\d+)$"),
          "test_cli_unreachable_scheduler_fails_within_the_timeout's bound"),
    Input(r"so a study of (10 000 000) samples takes the memory",
          lambda: _robustness_consts()["max"], "MAX_SAMPLES, the largest study"),
    Input(r"\(a standard error of about (\S+);", lambda: _robustness_consts()["se"],
          "1/sqrt(SENSITIVITY_SAMPLES)"),
    Input(r"matter \((\d+) samples with the report's fixed seed, local processes; (\d+) serial "
          r"samples in the\s+quick setting\), and a table of the study conditioned on the "
          r"flutter data for the linear\s+controllers \((\d+) samples; (\d+) quick\)",
          lambda: _robustness_consts()["report"],
          "report.flutter_robustness_section's FULL_SAMPLES, QUICK_SAMPLES, CONDITIONED_SAMPLES"),
)


def _robustness_nominals() -> dict[str, tuple[float, ...]]:
    """The nominal values the uncertainty table names: the published-data frequencies'
    distance from the measured ones (%), the assumed damping with its range, the calibrated
    section factor, the actuator's frequency and damping with the damping's range, and the
    flutter-data filter's default tolerance and the Mach numbers of the data file."""
    from gncbench.flutter.analysis.calibration import load_flutter_data
    from gncbench.flutter.model.wing import SECTION_FACTOR
    from gncbench.flutter.studies.robustness.data_filter import FlutterDataFilter
    from gncbench.flutter.studies.robustness.uncertainty import UncertaintyModel

    pub, a = _wing()
    u = UncertaintyModel()
    zeta, da = a.damping_ratio_plunge, u.damping_plunge
    act = u.actuator_damping
    machs = tuple(pt.mach for pt in load_flutter_data())
    return {
        "freq": (100 * abs(pub.freq_plunge_measured_hz / pub.freq_plunge_uncoupled_hz - 1),
                 100 * abs(pub.freq_pitch_measured_hz / pub.freq_pitch_uncoupled_hz - 1)),
        "damping": (zeta + da.low, zeta + da.high, zeta),
        "section": (SECTION_FACTOR,),
        "actuator": (a.actuator_natural_frequency_hz, a.actuator_damping_ratio,
                     a.actuator_damping_ratio + act.low, a.actuator_damping_ratio + act.high),
        "filter": (FlutterDataFilter().tolerance, *machs),
        "machs": (machs[0], machs[-1]),
    }


def _rn(key: str) -> Callable[[], tuple[float, ...]]:
    return lambda: _robustness_nominals()[key]


_ROB_NOMINALS = (
    Input(r"differ from the published-data ones by (\S+) % \(plunge\) and (\S+) % \(pitch\)",
          _rn("freq"), "PUBLISHED: measured against sqrt(k/m) wind-off frequencies"),
    Input(r"plunge damping ratio \((\S+) \.\. (\S+)\)[^|]*\|[^|]*around the assumed (\S+) \|",
          _rn("damping"), "WingAssumptions.damping_ratio_plunge +- UncertaintyModel's range"),
    Input(r"`AeroModel\.section_factor`, calibrated (\S+)\)", _rn("section"),
          "wing.SECTION_FACTOR"),
    Input(r"actuator natural frequency \((\d+) Hz nominal\)[\s\S]*?actuator damping ratio "
          r"\((\S+) nominal\) \| assumed; (\S+)-(\S+) covers", _rn("actuator"),
          "WingAssumptions.actuator_*, and the damping's range of UncertaintyModel"),
    Input(r"`data_filter=FlutterDataFilter\(tolerance=(\S+)\)`[\s\S]*?file \(air, Mach "
          r"(\S+), (\S+),\s+(\S+), (\S+), (\S+)\)", _rn("filter"),
          "FlutterDataFilter().tolerance, the Mach numbers of calibration.load_flutter_data()"),
)


def _fg(*names: str) -> Callable[[], tuple[float, ...]]:
    """Constants of gncbench.flutter.analysis.frozen_gain (the exact frozen-gain test)."""
    def get() -> tuple[float, ...]:
        from gncbench.flutter.analysis import frozen_gain

        return tuple(float(getattr(frozen_gain, n)) for n in names)
    return get


_FROZEN_GAIN = (
    Input(r"coarse grid of (\d+) gains refined at its maximum by a bounded scalar search",
          _fg("COARSE_GAINS"), "frozen_gain.COARSE_GAINS"),
    Input(r"`sum rho / mu = r\^T A\^-1 c`, relative error < (\S+), else an error\)",
          _fg("RESIDUE_RTOL"), "frozen_gain.RESIDUE_RTOL"),
    Input(r"Cells that survive down to (\S+) of the ranges are the crossings",
          _fg("CELL_RTOL"), "frozen_gain.CELL_RTOL"),
    Input(r"`trace A\(k\)\^2`, computed from the matrix, to (\S+) relative \(a lost or doubled",
          _fg("SPECTRUM_RTOL"), "frozen_gain.SPECTRUM_RTOL"),
)


def _design_grid() -> tuple[float, ...]:
    from gncbench.flutter import DESIGN_POINTS

    machs = sorted({p.mach for p in DESIGN_POINTS.points})
    qs = sorted({p.q_psf for p in DESIGN_POINTS.points})
    a = {p.speed_of_sound_ftps for p in DESIGN_POINTS.points}
    assert {p.medium for p in DESIGN_POINTS.points} == {"air"} and len(a) == 1
    return (*machs, qs[0], qs[-1], a.pop())


_GRID = Input(r"\(Mach\s+\{(\S+), (\S+), (\S+), (\S+)\} x q \{(\d+), \.\.\., (\d+)\} psf, air, "
              r"a = (\d+) ft/s\)", _design_grid, "DESIGN_POINTS (Mach, q and a of the grid)")


def _eq8() -> tuple[float, ...]:
    """The note's Eq. (8) weights on the plant's 16 states, the unit scales of the reading
    (ft per m) and the actuator's stiffness."""
    import math

    from gncbench.flutter.controllers.lqg import note_weights
    from gncbench.units import FT

    _, a = _wing()
    n = 16
    w = note_weights(n, 1, 1)
    wn = 2 * math.pi * a.actuator_natural_frequency_hz
    return {"Q": (w.q[0, 0], n, n, w.r[0, 0]), "FT": (FT,),
            "weights": (w.q[0, 0], FT, w.q[0, 0] / FT**2, FT, FT**2, math.degrees(math.pi),
                        (180 / math.pi) ** 2),
            "actuator": (a.actuator_natural_frequency_hz, a.actuator_damping_ratio, wn**2)}


def _controller_consts() -> dict[str, tuple[float, ...]]:
    """The linear controllers' stated constants: the stability tolerance (as the bound on
    Re), the Riccati residual bound, the evaluation's response and turbulence settings, the
    gust intensity (ft/s), the reduced controller's default order and the disk-margin test's
    frequency grid."""
    from docs_commands import ROOT
    from gncbench.flutter.analysis.simulate import DrydenGust
    from gncbench.flutter.controllers import law, lqg
    from gncbench.flutter.evaluation.registry import REDUCED_DEFAULT_ORDER
    from gncbench.flutter.stability import STABILITY_TOL
    from gncbench.units import FT

    return {"tol": (-STABILITY_TOL,), "riccati": (lqg._RICCATI_RESIDUAL_TOL,),
            "response": (law.INITIAL_PITCH_DEG, law.INITIAL_RESPONSE_SECONDS,
                         1e3 * law.INITIAL_RESPONSE_DT),
            "turbulence": (law.TURBULENCE_SIM_SECONDS,),
            "sigma": (DrydenGust().sigma_mps / FT,),
            "order": (REDUCED_DEFAULT_ORDER,), "grid": (float(re.search(
                r"^W = np\.logspace\(\S+, \S+, (\d+)\)$", (ROOT / "tests" / "flutter" /
                "evaluation" / "test_flutter_linear_evaluate.py").read_text(),
                re.M).group(1)),)}


def _note_scales() -> tuple[float, ...]:
    """The NOTE_UNITS scales of theta, thetadot, lag1_fh, lag5_ftheta, delta, deltadot and the
    command (the rows of the table whose scale is one number)."""
    from gncbench.flutter.controllers.note_units import NOTE_UNITS, variable_scale

    names = ("theta", "thetadot", "lag1_fh", "lag5_ftheta", "delta", "deltadot", "delta_cmd")
    s = [variable_scale(n, NOTE_UNITS) for n in names]
    assert s[0] == s[1] and s[2] == s[3] and s[4] == s[5], s
    return (s[0], s[2], s[4], s[6])


def _cc(key: str) -> Callable[[], tuple[float, ...]]:
    return lambda: _controller_consts()[key]


def _q_at_mach_085() -> tuple[float, ...]:
    """``q = gamma p M^2 / 2`` of air (gamma 1.4) at Mach 0.85 (MACH_MAX), at one standard
    atmosphere (101 325 Pa) and at 4.5 of them."""
    from gncbench.flutter.model.conditions import MACH_MAX
    from gncbench.units import PSF

    q = 1.4 * (101325.0 / PSF) * MACH_MAX**2 / 2
    return (MACH_MAX, q, 4.5 * q, 4.5)


_Q_MAX = (r"at Mach (\S+) is about (\d+) psf at one\s+atmosphere, about (\S+) psf in a tunnel "
          r"pressurised to (\S+) atm")


def _length_extremes() -> tuple[float, ...]:
    """cli.md's example lengths outside LENGTH_RANGE, and the factor l^2 of the cost J at the
    small one in double precision (``J = J(1) l^2``): a subnormal length squared underflows to
    0; the large one squared overflows."""
    import math
    import sys

    from gncbench.tether.dynamics import LENGTH_RANGE

    small, big = 1e-320, 1e300
    assert 0 < small < sys.float_info.min and small < LENGTH_RANGE[0]  # subnormal, refused
    assert big > LENGTH_RANGE[1] and math.isinf(big * big)
    return (small, small * small, big)


def _density_at_tiny_a() -> tuple[float, ...]:
    """The density (slug/ft^3) at the max-q point with a speed of sound of 0.001 ft/s: the
    package's density at the lowest speed of sound it accepts, times ``(a_min / a)^2``
    (``rho = 2 q / (M a)^2``)."""
    import dataclasses

    from gncbench.flutter import DESIGN_POINTS
    from gncbench.flutter.model.conditions import SPEED_OF_SOUND_RANGE_FTPS

    a, a_min = 0.001, SPEED_OF_SOUND_RANGE_FTPS[0]
    p = DESIGN_POINTS.max_q_point
    assert (p.mach, p.q_psf) == (0.77, 225.0), p
    lowest = dataclasses.replace(p, speed_of_sound_ftps=a_min)
    return (a, lowest.density_slugft3 * (a_min / a) ** 2)


def _naca_thickness() -> tuple[float, ...]:
    """The thickness (% of the chord) of the NACA 0012 section of the shipped flutter data
    (a NACA four-digit section's last two digits)."""
    from gncbench.flutter.analysis.calibration import DATA_FILE

    return (float(re.fullmatch(r"papa_naca\d\d(\d\d)_flutter_air\.csv", DATA_FILE).group(1)),)

def _boundary_scan() -> tuple[float, ...]:
    """The defaults of closed_loop_boundary: q_min, q_max, step, tol (psf)."""
    import inspect

    from gncbench.flutter.evaluation.closed_loop_boundary import closed_loop_boundary

    p = inspect.signature(closed_loop_boundary).parameters
    return tuple(p[n].default for n in ("q_min_psf", "q_max_psf", "step_psf", "tol_psf"))


def _study_steps() -> tuple[float, ...]:
    """The linear study's boundary scan steps (psf): every law, the scheduled law."""
    import inspect

    from gncbench.flutter.studies.linear import run_linear_study

    p = inspect.signature(run_linear_study).parameters
    return (p["boundary_step_psf"].default, p["boundary_step_scheduled_psf"].default)


def _kfuzz_calls() -> tuple[float, ...]:
    """Kfuzz evaluations of a 24-point sweep, in millions (4 per RK4 step of the disturbance
    record and of the turbulence burn-in and record), and those durations (s)."""
    from gncbench.flutter.controllers import law
    from gncbench.flutter.controllers.fuzzy.simulate import RK4_MAX_STEP_S
    from gncbench.flutter.evaluation import fuzzy_sweep as fs

    seconds = fs.DECAY_CHECK_SECONDS + fs.TURBULENCE_BURN_IN_S + law.TURBULENCE_SIM_SECONDS
    return (4 * _n_points() * seconds / RK4_MAX_STEP_S / 1e6, fs.DECAY_CHECK_SECONDS,
            fs.TURBULENCE_BURN_IN_S, law.TURBULENCE_SIM_SECONDS)


INPUTS: dict[str, tuple[Input, ...]] = {
    "flutter_controllers.md": (
        Input(r"`closed_loop_boundary` scans q from (\d+) to (\d+) psf \((\S+) psf\s+steps;"
              r"[\s\S]*?refines every change of\s+stability to (\S+) psf", _boundary_scan,
              "closed_loop_boundary's defaults"),
        Input(r"\((\S+) psf\s+steps; (\d+) psf for the scheduled law, redesigned at every q\)",
              _study_steps, "run_linear_study's boundary_step_psf, boundary_step_scheduled_psf"),
        _GRID,
        Input(r"`Q = 100 I` \((\d+) x (\d+)\), `R = 1`", lambda: _eq8()["Q"][1:3],
              "the note's Eq. (8) on the plant's states"),
        Input(r"\| `theta`, `thetadot` \| rad, rad/s \| (\d+) \|\n\| `lag1_fh` \.\.\. "
              r"`lag5_ftheta` \|[^\n]*\| (\d+) \|\n\| `delta`, `deltadot` \(actuator\) \| rad, "
              r"rad/s \| (\d+) \|\n\| command `u` \| rad \| (\d+) \|", _note_scales,
              "note_units.variable_scale on NOTE_UNITS"),
        Input(r"\(Re >= (\S+) 1/s, the one stability test", _cc("tol"), "STABILITY_TOL"),
        Input(r"\(all Re < (\S+) 1/s, `gncbench\.flutter\.stability`\)", _cc("tol"),
              "STABILITY_TOL"),
        Input(r"checked: residual below (\S+) and closed loop stable", _cc("riccati"),
              "lqg._RICCATI_RESIDUAL_TOL"),
        Input(r"response to a (\d+) deg initial pitch \(other states zero\), (\d+) s sampled "
              r"at (\d+) ms", _cc("response"), "law.INITIAL_PITCH_DEG, INITIAL_RESPONSE_*"),
        Input(r"peaks from a seeded (\d+) s\s+realisation", _cc("turbulence"),
              "law.TURBULENCE_SIM_SECONDS"),
        Input(r"in the Dryden turbulence \(sigma (\d+) ft/s\)", _cc("sigma"),
              "DrydenGust().sigma_mps"),
        Input(r"`--order` is for `reduced` \(default (\d+),", _cc("order"),
              "registry.REDUCED_DEFAULT_ORDER"),
        Input(r"`control\.disk_margins` on a (\d+)-point grid", _cc("grid"),
              "tests/flutter/evaluation/test_flutter_linear_evaluate.py: W"),
        Input(r"lift\s+slope per rad, flap limit \+-(\d+) deg", _flap_limit, "FLAP_LIMIT_DEG"),
        Input(r"cites it: mass (\S+) slug, pitch inertia (\S+) slug ft\^2, lift\s+slope per "
              r"rad, flap limit \+-(\d+) deg;[\s\S]*?mass (\S+) slug and pitch inertia (\S+)\s+"
              r"slug ft\^2 \(`wing\.PUBLISHED`", _waszak_figures,
              "note_units.NOTE_UNITS_SOURCE (Waszak's figures), PUBLISHED.mass, .inertia_pitch"),
        Input(r"\| `h`, `hdot` \| ft, ft/s \| 1/(\S+) \|", lambda: _eq8()["FT"], "units.FT"),
        Input(r"\| accelerometer `y` \| ft/s\^2 \| 1/(\S+) \|", lambda: _eq8()["FT"], "units.FT"),
        Input(r"The design itself works on the plant's (\d+) SI states", lambda: (16,),
              "the plant's states (checked by the plant tests)"),
        Input(r"weight is `(\d+)/(\S+)\^2 = (\d+)` per m\^2 and the accelerometer noise intensity"
              r"\s+`(\S+)\^2 = (\S+)` \(m/s\^2\)\^2 s\.[\s\S]*?in degrees an angle's weight is "
              r"`\((\d+)/pi\)\^2 = (\d+)` times", lambda: _eq8()["weights"],
              "Eq. (8)'s Q on ft, the foot, and the degree"),
        Input(r"the actuator \((\d+) Hz, damping (\S+),\s+stiffness (\S+) s\^-2\)",
              lambda: _eq8()["actuator"], "WingAssumptions.actuator_*, (2 pi f)^2"),
        Input(r"finds the same closed-loop poles \(relative (\S+)\) and the same `K\(s\)`\s+after "
              r"the transformation back \(relative (\S+)\)",
              lambda: _in_test_function("flutter/studies/test_flutter_linear_claims.py",
                                        "test_default_design_is_eq8_on_feet_and_radians",
                                        r"assert_allclose\(got, want, rtol=([^,]+),",
                                        r"assert_allclose\(k_si, k_eng, rtol=([^)]+)\)"),
              "test_default_design_is_eq8_on_feet_and_radians's tolerances"),
        Input(r"separately generated gust\s+record \((\d+) % statistical tolerance\)",
              lambda: tuple(100 * v for v in _in_test_function(
                  "flutter/analysis/test_flutter_linear_simulate.py",
                  "test_lyapunov_rms_matches_seeded_simulation", r"rtol=([^)]+)\)$")),
              "test_lyapunov_rms_matches_seeded_simulation's tolerance (in %)"),
        Input(r"a test finds the open-loop flutter point this way to (\S+) psf",
              lambda: _in_test_function("flutter/test_flutter_one_definition.py",
                                        "test_closed_loop_boundary_finds_the_open_loop_root",
                                        r"ref\.q_psf, abs=([^)]+)\)"),
              "test_closed_loop_boundary_finds_the_open_loop_root's tolerance"),
        Input(r"`peak_\*` are peaks after the (\d+) deg pitch disturbance",
              lambda: _cc("response")()[:1], "law.INITIAL_PITCH_DEG"),
    ),
    "flutter_fuzzy.md": (
        Input(r"on (\d+) frozen gains, and checked on\s+the result\):\s+\* C1: every frozen-gain "
              r"loop at max q stable, largest real part at most (\S+) 1/s;\s+\* C2: [^;]*?at most "
              r"(\S+) 1/s\s+\(checked on (\d+) gains:[\s\S]*?\) at least (\d+) "
              r"\(`MAXQ_MIN_INFLUENCE`\)[\s\S]*?at the RK4 step h = (\d+) ms \(RK4's\s+stability "
              r"interval is (\S+) on the real axis\);\s+\* C5: the peak command after the (\d+) "
              r"deg disturbance \(observer at rest\) at most (\d+) deg[\s\S]*?within the \+-(\d+) "
              r"deg\s+flap limit in the nonlinear response at the (\d+) ms step and at (\S+) ms",
              _maxq_constraints, "design.SEARCH_GAINS, COMPENSATOR_MARGIN, DENSE_GAINS, "
              "MAXQ_MIN_INFLUENCE, PEAK_COMMAND_DESIGN_DEG, FLAP_LIMIT_DEG; RK4_MAX_STEP_S, "
              "RK4_REAL_AXIS_BOUND, law.INITIAL_PITCH_DEG"),
        Input(r"K1-K3 are therefore retuned \(K4 = (\S+) kept\)", _claims_consts("K4"),
              "design.K4_NOTE"),
        Input(r"Both: K4 = (\S+) of the note", _claims_consts("K4"), "design.K4_NOTE"),
        Input(r"instead of the rule's \d+: with (\d+) the compensator",
              _fd("OBSERVER_SPEED_FACTOR"), "observer.OBSERVER_SPEED_FACTOR"),
        Input(r"the factor (\d+) none of them has a stable compensator, with (\S+) \d+ of them do",
              _fd("OBSERVER_SPEED_FACTOR", "OBSERVER_SPEED"),
              "observer.OBSERVER_SPEED_FACTOR, design.OBSERVER_SPEED"),
        Input(r"\| R_min \| worst real part, best seed \((\d+) gains x 24 points\)",
              _claims_consts("dense"), "design.DENSE_GAINS"),
        Input(r"\| R_min \| worst real part \((\d+) gains x 24 points\)", _claims_consts("dense"),
              "design.DENSE_GAINS"),
        Input(r"stable at all 24 points over (\d+) gains with a worst real part of at most (\S+) "
              r"1/s",
              _claims_consts("dense", "margin"), "design.DENSE_GAINS, ENVELOPE_MARGIN"),
        Input(r"in which Kfuzz does real work \(R >= (\S+)\)", _claims_consts("R"),
              "fuzzy_diagnostics.INFLUENCE_MIN (the claim's R)"),
        Input(r"\*an envelope design with Kfuzz influence R >= (\S+) was found\*",
              _claims_consts("R"), "fuzzy_diagnostics.INFLUENCE_MIN (the claim's R)"),
        Input(r"holds if a frozen Kfuzz gives\s+a decay rate above (\S+) 1/s",
              _claims_consts("decay"), "tuning.REQUIRED_DECAY_RATE"),
        Input(r"the peak command after the (\d+) deg disturbance within a factor (\d+) either way"
              r"\s+\(`RESEMBLANCE_FACTOR`\)", _claims_consts("pitch", "resemblance"),
              "law.INITIAL_PITCH_DEG, studies.fuzzy.RESEMBLANCE_FACTOR"),
        Input(r"runs both designs at\s+(\d+) ms and (\S+) ms and requires the same stable points",
              _claims_consts("h_ms", "half_h_ms"), "RK4_MAX_STEP_S and half of it"),
        Input(r"\| `peak_command` \| `max \|u\|` after the (\d+) deg pitch disturbance",
              _claims_consts("pitch"), "law.INITIAL_PITCH_DEG"),
        Input(r"\*\*Observer \(assumption\)\.\*\* Full order \((\d+) states\)",
              lambda: (_plant_order(),), "the plant's states (a full-order observer)"),
        Input(r"the controller is linear \((\d+) states: the observer and `x9`, `x10`\)",
              lambda: (_plant_order() + 2,), "the plant's states + x9, x10"),
        Input(r"The frozen gains are the (\d+)\s+of the sweep", _diagnostic_gains,
              "diagnose's n_frozen default (FROZEN_GRID), equal to the sweep's"),
        Input(r"inside RK4's stability interval \((\S+) on the real axis\)",
              _dg("RK4_REAL_AXIS_BOUND"), "RK4_REAL_AXIS_BOUND"),
        Input(r"gives per point: the largest real\s+part over (\d+) frozen gains spanning the "
              r"whole output range, the decay ratio of the disturbance\s+response \(peak pitch in "
              r"the last second of (\d+) s over the first second\)[\s\S]*?definitions \((\d+) deg "
              r"pitch disturbance, (\d+) s at (\d+) ms; Dryden gust sigma_w = (\d+) ft/s,\s+L_w = "
              r"(\d+) ft\)\. One stated difference: the fuzzy RMS in turbulence is the RMS of a "
              r"seeded (\d+) s\s+record after a (\d+) s burn-in", _fuzzy_sweep_defs,
              "fuzzy_sweep.sweep's n_frozen, DECAY_CHECK_SECONDS, TURBULENCE_BURN_IN_S; "
              "law.INITIAL_*, TURBULENCE_SIM_SECONDS; DrydenGust()"),
        Input(r"\| >= (\S+) \(`INFLUENCE_MIN`\) \|", _dg("INFLUENCE_MIN"), "INFLUENCE_MIN"),
        Input(r"\| >= (\S+) \(`DISK_MARGIN_MIN`\) \|", _dg("DISK_MARGIN_MIN"),
              "DISK_MARGIN_MIN"),
        Input(r"\| <= (\d+) deg, the BACT flap travel \(`FLAP_LIMIT_DEG`\) \|",
              _dg("FLAP_LIMIT_DEG"), "FLAP_LIMIT_DEG"),
        Input(r"\| <= (\S+) \(`SATURATION_MAX`\) \|", _dg("SATURATION_MAX"), "SATURATION_MAX"),
        Input(r"\| <= (\S+) \(`TRACKING_MAX`\) \|", _dg("TRACKING_MAX"), "TRACKING_MAX"),
        Input(r"\| <= (\S+), RK4's real-axis bound;.*?half-disc of radius (\S+) \|",
              lambda: _dg("RK4_REAL_AXIS_BOUND")() * 2, "RK4_REAL_AXIS_BOUND"),
        Input(r"The disk margin (\S+) tolerates loop-gain\s+factors (\S+)-(\S+) \(\+-(\S+) "
              r"dB\) together with \+-(\S+) deg of phase[^|]*?Below R = (\S+) \((\S+) dB "
              r"between the ends", _disk_margin_meaning,
              "DISK_MARGIN_MIN and INFLUENCE_MIN, through the balanced disk's formulas"),
        Input(r"a (\d+)-point logarithmic grid from (\S+) to\s+(\S+) rad/s",
              lambda: (*_dg("MARGIN_FREQUENCIES")(), *_diag_w_range()),
              "MARGIN_FREQUENCIES and the grid's range"),
        Input(r"\| (\d+) deg pitch disturbance, the (\d+) s metrics window \| (\d+) ms \| (\d+) "
              r"ms \(`[^`]*`\) \|\n\| its continuation to (\d+) s \(decay check only\) \| (\d+) "
              r"ms \| (\d+) ms \(`[^`]*`\) \|\n\| Dryden turbulence, (\d+) s burn-in and a (\d+) "
              r"s record \| (\d+) ms \| (\d+) ms \(`[^`]*`\) \|", _steps_ms,
              "law.INITIAL_*, TURBULENCE_SIM_*, fuzzy simulate.RK4_MAX_STEP_S, "
              "fuzzy_sweep.DECAY_*, TURBULENCE_*"),
        Input(r"\(damping ratio below (\S+): the flutter and plunge modes\)",
              _fd("OBSERVER_MIN_DAMPING"), "observer.OBSERVER_MIN_DAMPING"),
        Input(r"with a damping ratio of (\S+) \(`OBSERVER_SPEED_FACTOR`",
              _fd("OBSERVER_MIN_DAMPING"), "observer.OBSERVER_MIN_DAMPING"),
        Input(r"The shipped designs use the multiple (\S+), not the rule's default (\d+)",
              _fd("OBSERVER_SPEED", "OBSERVER_SPEED_FACTOR"),
              "design.OBSERVER_SPEED, observer.OBSERVER_SPEED_FACTOR"),
        Input(r"With K1 = (\S+), K2 = (\S+), K3 = (\S+), K4 = (\S+) the frozen-gain loop",
              _fd("NOTE_GAINS"), "controller.NOTE_GAINS (the note's constants)"),
        Input(r"Box: omega_f (\S+)-(\S+) rad/s, zeta_f (\S+)-(\S+),\s+g (\S+)-(\S+) "
              r"rad/\(rad/s\), k_min (\S+)-(\S+) \(`design\.BOUNDS`\)",
              _fd("omega_f", "zeta_f", "g", "k_min"), "design.BOUNDS"),
        Input(r"four iterations, last relative\s+change recorded\), the PS peak (\S+) of it "
              r"\(`SMALL_FRACTION`\), the universe (\S+) times it",
              _fd("SMALL_FRACTION", "UNIVERSE_FACTOR"),
              "design.SMALL_FRACTION, UNIVERSE_FACTOR"),
        Input(r"with a speed factor of (\S+)\s+\(`design\.OBSERVER_SPEED`\) instead of the "
              r"rule's (\d+):", _fd("OBSERVER_SPEED", "OBSERVER_SPEED_FACTOR"),
              "design.OBSERVER_SPEED, observer.OBSERVER_SPEED_FACTOR"),
        Input(r"over the 24 points x (\d+) frozen gains spanning the Kfuzz range",
              _fd("ENVELOPE_SEARCH_GAINS"), "design.ENVELOPE_SEARCH_GAINS"),
        Input(r"The\s+result\s+is\s+checked\s+on\s+(\d+)\s+gains", _fd("DENSE_GAINS"),
              "design.DENSE_GAINS"),
        Input(r"against R_min in\s+\((\S+), (\S+), (\S+), (\S+), (\S+)\), two seeds each",
              _fd("FRONTIER_INFLUENCES"), "design.FRONTIER_INFLUENCES"),
        Input(r"\(popsize (\d+), (\d+) generations, (\d+) Nelder-Mead iterations: at most",
              _fd("ENVELOPE_BUDGET"), "design.ENVELOPE_BUDGET"),
        Input(r"with a worst real part of at most (\S+) 1/s\s+\(`ENVELOPE_MARGIN`\)",
              lambda: (-_fd("ENVELOPE_MARGIN")()[0],), "design.ENVELOPE_MARGIN"),
        Input(r"output triangles equally spaced from `k_VS` to (1)\.", _kfuzz_top,
              "the shipped designs' Kfuzz centres (equally spaced, the last the top)"),
        Input(r"`FuzzySystem\.evaluate` to (\S+) at random inputs "
              r"\(`test_kfuzz_surface_is_the_exact_engine`",
              _fc("test_kfuzz_surface_is_the_exact_engine",
                  r"assert_allclose\(sf\(a, b\), exact\(a, b\), rtol=0, atol=(\S+)\)"),
              "test_kfuzz_surface_is_the_exact_engine's tolerance"),
        Input(r"loop equals the engine at the recorded states to (\S+) along a disturbance",
              _fc("test_kfuzz_along_trajectory_equals_python_engine",
                  r"assert_allclose\(sim\.kfuzz\[0\], k, rtol=0, atol=(\S+)\)$"),
              "test_kfuzz_along_trajectory_equals_python_engine's tolerance"),
        Input(r"The defaults are placeholders \((\d+) degree of\s+pitch and (\d+) degree at (\d+) "
              r"Hz in pitch rate as scales\)", _placeholder_scales,
              "rules._X2_SCALE, _X4_SCALE (the defaults of Table1Parameters)"),
        Input(r"map them to an (\d+)-vector for optimisers",
              _table1_vector_length,
              "Table1Parameters.to_vector's length"),
        Input(r"over (\d+) values of `Kfuzz` spread logarithmically\s+over \[(\S+), (\S+)\] the",
              _note_scan, "test_note_gains_do_not_stabilise_the_design_point's gains"),
        Input(r"K1 = (\d+) zeta_f omega_f, K3 = sign\(s\) g / K1, so that `g` is the "
              r"high-frequency gain from the\s+pitch-rate estimate to the command at Kfuzz = "
              r"(\d+) and", _parametrisation, "design.gains_from_vector at a sample vector"),
        Input(r"in the nonlinear (\d+) deg pitch disturbance response at\s+max q \(a fixed-point "
              r"iteration from the Kfuzz = (\d+) response", _membership_start,
              "design.scale_memberships (its disturbance and its starting Kfuzz)"),
        Input(r"\(sigma_w = (\d+) ft/s\)\. In turbulence the estimates",
              lambda: _fuzzy_sweep_defs()[5:6], "DrydenGust().sigma_mps"),
        Input(r"the sign\s+of its K3 = (\S+) cannot be compared",
              lambda: _fd("NOTE_GAINS")()[2:3], "controller.NOTE_GAINS.k3"),
        Input(r"both\s+shipped designs have K3 < (0)\.", _shipped_k3_sign,
              "the shipped designs' K3 (tuning.shipped_design), both negative"),
        Input(r"at most (\d+) evaluations, each (\d+)\s+eigenvalue problems of order (\d+)\)",
              _envelope_budget_cost, "ENVELOPE_BUDGET.evaluations, ENVELOPE_SEARCH_GAINS x "
              "the points, the closed loop's order"),
        Input(r"pushes k_min to the top of its box \((\S+)\)", _k_min_top,
              "design.BOUNDS (the shipped envelope design's k_min is at its top)"),
        Input(r"For R_min >= (\S+) no design\s+stable at all 24 points was found",
              lambda: _fd("FRONTIER_INFLUENCES")()[1:2], "design.FRONTIER_INFLUENCES[1]"),
        Input(r"200 Nelder-Mead iterations: at most (\d+) evaluations; each took",
              _six_times_budget,
              "DesignBudget(10, 30, 200).evaluations (the commands' budget)"),
        Input(r"compares \(gains to (\S+), memberships to (\S+): the search is",
              lambda: _in_test("flutter/controllers/test_flutter_fuzzy_design.py",
                               r"^SEARCH_RTOL = (\S+)$", r"^FASTMATH_RTOL = (\S+)$"),
              "test_tuning_reproduces_the_shipped_design's SEARCH_RTOL, FASTMATH_RTOL"),
        Input(r"one seeded draw per (\d+) ms interval", lambda: _steps_ms()[9:10],
              "law.TURBULENCE_SIM_DT"),
        Input(r"DOP853 \(rtol (\S+), atol (\S+)\) on\s+`nonlinear_rhs`[^*]*?over\s+the first "
              r"(\S+) s of the (\d+) deg disturbance[^*]*?the compiled loop at the (\d+) ms step\. "
              r"Bounds \(relative to\s+each signal's peak\): plunge (\S+), pitch (\S+), deflection "
              r"(\S+), deflection rate (\S+),\s+command (\S+), every state (\S+), Kfuzz (\S+) "
              r"absolute; a quarter of the step must reduce the\s+pitch error by more than "
              r"(\d+)\. The (\d+) ms step does not resolve", _solve_ivp_check,
              "test_nonlinear_simulation_matches_solve_ivp's settings and bounds"),
        Input(r"between the same gust increments over (\S+) s at the (\d+) ms step\s+"
              r"\(`test_nonlinear_turbulence_matches_solve_ivp`, slow: plunge and pitch within "
              r"(\S+), every\s+state within (\S+) of its peak\)", _turbulence_ivp_check,
              "test_nonlinear_turbulence_matches_solve_ivp's settings and bounds"),
        Input(r"against the exact matrix exponential over (\S+) s \(within\s+(\S+) of the state "
              r"peak; error ratio (\d+)-(\d+) for half the step",
              _fc("test_frozen_gain_simulation_matches_matrix_exponential",
                  r"expm\(loop\.a\(k\) \* (\S+)\) @ z0", r"atol=(\S+) \* np\.abs\(exact\)",
                  r"assert (\S+) < e\[2e-3\] / e\[1e-3\]", r"e\[2e-3\] / e\[1e-3\] < (\S+)$"),
              "test_frozen_gain_simulation_matches_matrix_exponential's window and bounds"),
        Input(r"the `x2hat` universe lies within\s+\+-pi/(\d+) rad",
              _x2hat_universe_limit,
              "tuning.X2HAT_UNIVERSE_MAX_RAD"),
        Input(r"scans\s+the whole of it \((\d+) gains\)", _diagnostic_gains,
              "controller.FROZEN_GRID (the frozen-gain analysis of a custom system)"),
        Input(r"they\s+agree to (\S+) relative in `tests/flutter/evaluation/"
              r"test_flutter_fuzzy_diagnostics\.py`",
              lambda: _in_test_function("flutter/evaluation/test_flutter_fuzzy_diagnostics.py",
                                        "test_frozen_disk_margins_agree_with_slicot",
                                        r"assert_allclose\(fast, ref, rtol=(\S+)\)"),
              "test_frozen_disk_margins_agree_with_slicot's tolerance"),
        Input(r"largest real part (\S+) 1/s, but its compensator is unstable \(largest real part "
              r"(\S+) 1/s\),\s+its disk margin at max q is (\S+), its peak command (\S+) deg, "
              r"`x2hat` sits on the flat part of\s+the surface (\d+) % of the time and its RMS "
              r"error is (\S+) times the RMS pitch: (\d+) of (\d+) checks pass", _degenerate_case,
              "the degenerate design's values pinned by "
              "test_degenerate_design_is_visible_at_a_glance"),
        Input(r"compares the frozen-gain `K\(jw\)` \(to (\S+) relative\)\s+and Kfuzz at sample "
              r"inputs \(to (\S+)\)",
              lambda: _in_test_function("flutter/controllers/test_flutter_fuzzy_export.py",
                                        "test_round_trip_by_hand",
                                        r"_freq\(k_of\(k\), W\), _freq\(c\.frozen\(k\), W\), "
                                        r"rtol=(\S+)\)", r"assert_allclose\(got, ref, rtol=0, "
                                        r"atol=(\S+)\)"),
              "test_round_trip_by_hand's tolerances"),
        Input(r"in a seeded sample of (\d+) designs\s+of the search box, (\d+) give a stable loop "
              r"at five frozen gains; with\s+the factor (\d+) none of them has a stable "
              r"compensator, with (\S+) (\d+) of them do", _observer_speed_sample,
              "tests/data/fuzzy_observer_speed.json, what the page's script writes"),
        Input(r"\(criterion: within a\s+factor (\d+) in turbulence RMS pitch",
              _claims_consts("resemblance"), "studies.fuzzy.RESEMBLANCE_FACTOR"),
    ),

    "tether.md": (
        *_TETHER_TESTS,
        Input(r"\((\S+) <= tol <= (\S+); below (\S+) the n\^2 eps round-off",
              lambda: (*_tether_ranges()[6:8], _tether_ranges()[6]), "problem.TOL_RANGE"),
        Input(r"the residuals\s+at (\d+) and (\d+) give the decay rate",
              lambda: (_tc("START_DEGREE")()[0],
                       round(_tc("START_DEGREE")()[0] * _tc("DEGREE_GROWTH")()[0])),
              "START_DEGREE and START_DEGREE x DEGREE_GROWTH"),
        Input(r"Damped Newton at degree (\d+) \(`guesses\.START_DEGREE`\)", _tc("START_DEGREE"),
              "guesses.START_DEGREE"),
        Input(r"`geodesic\.COARSE_TOL` = (\S+) \(", _tc("COARSE_TOL"), "geodesic.COARSE_TOL"),
        Input(r"interpolation to degree (\d+) \(`geodesic\.DEGREE_GROWTH` = (\S+)\)",
              lambda: (round(_tc("START_DEGREE")()[0] * _tc("DEGREE_GROWTH")()[0]),
                       *_tc("DEGREE_GROWTH")()),
              "START_DEGREE x DEGREE_GROWTH, and DEGREE_GROWTH"),
        Input(r"`_newton\.MAX_BROYDEN` = (\d+)\)", _tc("MAX_BROYDEN"), "_newton.MAX_BROYDEN"),
        Input(r"`_newton\.CHORD_CONTRACTION` = (\S+);", _tc("CHORD_CONTRACTION"),
              "_newton.CHORD_CONTRACTION"),
        Input(r"Below degree (\d+) \(`ELIMINATE_FROM_DEGREE`\)", _tc("ELIMINATE_FROM_DEGREE"),
              "_elimination.ELIMINATE_FROM_DEGREE"),
        Input(r"\(at\s+least (\d+), `WARM_DEGREE`\)", _tc("WARM_DEGREE"), "guesses.WARM_DEGREE"),
        Input(r"## Results \(default tolerance (\S+),", _tc("DEFAULT_TOL"), "problem.DEFAULT_TOL"),
        Input(r"\| result \(note's deployment, tol (\S+)\) \|", _tc("DEFAULT_TOL"),
              "problem.DEFAULT_TOL"),
        Input(r"Hill / Clohessy-Wiltshire gradient (\d+) Omega\^2", _tc("GRAVITY_GRADIENT"),
              "dynamics.GRAVITY_GRADIENT"),
        Input(r"the equilibrium tension on the vertical is\s+(\d+) l0;", _tc("GRAVITY_GRADIENT"),
              "dynamics.GRAVITY_GRADIENT (T = 3 m Omega^2 l at rest on the vertical)"),
        Input(r"tension law gains omega_n = (\d+) Omega", _tc("DEFAULT_OMEGA_N"),
              "laws.DEFAULT_OMEGA_N"),
        Input(r"exponential profile, omega_n = (\d+), critical damping", _tc("DEFAULT_OMEGA_N"),
              "laws.DEFAULT_OMEGA_N"),
        Input(r"Outside lengths (\S+)-(\S+), ratio 1/(\d+)-(\d+) or (\S+)-(\S+) orbits",
              lambda: _tether_ranges()[:6], "LENGTH_RANGE, RATIO_RANGE, ORBITS_RANGE"),
        Input(r"\((\d+) degrees of\s+margin, `_newton\.DEGREE_MARGIN`\)",
              lambda: (_tether_newton().DEGREE_MARGIN,), "_newton.DEGREE_MARGIN"),
        Input(r"At degree (\d+) the Newton matrix is\s+(\d+) x (\d+) instead of (\d+) x (\d+) "
              r"\(a test[\s\S]*?the\s+(\d+) x (\d+) system at degree (\d+) is cheaper",
              _newton_sizes, "test_newton_matrix_sizes_at_degrees_54_and_16 (factorise's LU)"),
        Input(r"\| exact at random points \((\S+)\) \|",
              lambda: _in_test_function("tether/test_tether_sympy.py",
                                        "test_code_rhs_matches_derivation", r"rtol=(\S+),"),
              "test_code_rhs_matches_derivation's tolerance"),
        Input(r"\(DOP853, rtol (\S+)\) \|", lambda: (_tether_validate().RESIM_RTOL,),
              "validate.RESIM_RTOL"),
        Input(r"`solve_bvp` from costates perturbed by (\d+) %\) \| J agrees to (\S+) for "
              r"deployment, retrieval, 4x in (\S+) orbits;",
              lambda: (100 * (1 - _in_test("tether/test_tether_realtime_ocp.py",
                                           r"-p_q \* (\S+), ")[0]),
                       *_in_test_function("tether/test_tether_realtime_ocp.py",
                                          "test_fixed_duration_optimum_equals_realtime_pontryagin",
                                          r"j == pytest\.approx\(opt\.J, rel=(\S+)\)",
                                          r"\(1\.0, 4\.0, (\S+)\)\]\)")),
              "the real-time Pontryagin test's costate perturbation, tolerance and third case"),
        Input(r"sqrt\(-2 p_t\) = \S+ l0 Omega \(checked to (\S+) in the tests\)",
              lambda: _in_test_function("tether/test_tether_api.py",
                                        "test_fixed_duration_optimum_is_mirror_symmetric_too",
                                        r"\(-2\.0 \* dep\.p_t\) \*\* 0\.5, rel=(\S+)\)"),
              "test_fixed_duration_optimum_is_mirror_symmetric_too's tolerance"),
    ),

    "flutter_robustness.md": (_GRID, _ROB_SAMPLES, _ROB_WORST, *_ROB_NOMINALS, *_FROZEN_GAIN,
                              *_ROB_STATED,
                              Input(r"`--connect-timeout` seconds \(default (\d+) s;",
                                    lambda: (_connect_timeout(),),
                                    "gncbench.sweep.arguments.DEFAULT_CONNECT_TIMEOUT"), *(
        Input(rf"\| `{name}` \| (?:relative|absolute) \| (\S+)(?: %)? \.\. (\S+)",
              _uncertainty(name), f"UncertaintyModel().{name} (low, high; relative in %)")
        for name in _UNCERTAIN)),
    "fuzzy.md": (
        Input(r"the scheduler about (\S+) million times per 24-point sweep \(four times per "
              r"Runge-Kutta step\s+of the (\d+) s disturbance and the (\d+) s \+ (\d+) s "
              r"turbulence",
              _kfuzz_calls, "4 x 24 x the simulated seconds / RK4_MAX_STEP_S"),
        Input(r"\(range (1), (\d+) random inputs,[\s\S]*?for (\d+) to (\d+) samples; the tests "
              r"assert\s+\*\*\|error\| <= (\S+) h\^2 / \(hi - lo\)\*\* on it and on a Gaussian "
              r"system\. With the default \d+ samples\s+on a range of (1) that is (\S+)\.",
              _sampled_error, "test_sampled_mode_error_is_second_order's settings and bound"),
        Input(r"`tests/fuzzy/fuzzy_reference_impl\.py`: trapezoid formula,\s+(100 001)-point grid"
              r"[\s\S]*?agreement within (\S+) of the range \(centroid, bisector\) and (\S+) "
              r"\(maxima, grid-limited\)",
              lambda: (*_in_test("fuzzy/fuzzy_reference_impl.py",
                                 r"def reference\(spec, x, n_grid=(\S+)\):"),
                       *_in_test("fuzzy/test_fuzzy_engine.py", r"^TOL_INTEGRAL = (\S+)$",
                                 r"^TOL_MAXIMUM = (\S+)$")),
              "fuzzy_reference_impl.reference's n_grid, TOL_INTEGRAL, TOL_MAXIMUM"),
        Input(r"sampled at `samples` \(default (\d+)\)", lambda: _fuzzy_limits()[:1],
              "gncbench.fuzzy.model.DEFAULT_SAMPLES"),
        Input(r"With the default (\d+) samples", lambda: _fuzzy_limits()[:1],
              "gncbench.fuzzy.model.DEFAULT_SAMPLES"),
        Input(r"nested deeper than (\d+) levels, more than (\d+)\s", lambda: _fuzzy_limits()[1:],
              "gncbench.fuzzy.fcl.MAX_NESTING, gncbench.fuzzy.model.MAX_RULES"),
        Input(r"text files of at most (\d+) MiB and (\d+) MiB", lambda: _file_limits_mib()[1:3],
              "FCL_FILE_MAX_BYTES, CSV_MAX_BYTES"),
        Input(r"`gncbench.fuzzy.MAX_RULES` = (\d+) rules", lambda: _fuzzy_limits()[2:],
              "gncbench.fuzzy.model.MAX_RULES"),
        Input(r"naming the line of rule (\d+)\)", lambda: (_fuzzy_limits()[2] + 1,),
              "the first rule over MAX_RULES"),
        Input(r"`fuzzy_envelope\.fcl`, has (\d+)\)", _shipped_rules,
              "the rules of the shipped fuzzy_maxq.fcl and fuzzy_envelope.fcl"),
        Input(r"both cost\s+([\d.]+)-([\d.]+) ms per evaluation in Python \(see \*Performance\*\)",
              _fuzzy_library_costs_ms,
              "the scikit-fuzzy and simpful rows of the page's Performance table (fastest and "
              "slowest), in ms"),
        Input(r"gncbench uses NumPy (\d+);", _numpy_major, "the installed NumPy's major version"),
        Input(r"Random systems \((\d+)-(\d+) inputs,",
              lambda: (lambda lo, hi: (lo, hi - 1))(*_in_test(
                  "fuzzy/fuzzy_reference_impl.py", r"n_in or int\(rng\.integers\((\d+), \d+\)\)",
                  r"n_in or int\(rng\.integers\(\d+, (\d+)\)\)")),
              "random_spec's number of inputs (rng.integers(lo, hi): lo to hi - 1)"),
        Input(r"\(within (\d+) grid steps of\s+simpful's Riemann sum\) and against scikit-fuzzy "
              r"with max aggregation \(within (\S+)\)\.",
              lambda: (*_in_test_function(_ENG, "test_table1_against_simpful_bounded_sum",
                                          r"<= (\d+) \* h, "),
                       *_in_test_function(_ENG, "test_table1_against_scikit_fuzzy_max",
                                          r"<= (\S+), \(x\[n\]")),
              "the simpful and scikit-fuzzy tests' tolerances"),
        Input(r"equals the NumPy path to (\S+) on random systems; the uncompiled kernel\s+"
              r"\(`NUMBA_DISABLE_JIT=1`\) equals the compiled one to (\S+)\.",
              lambda: (*_in_test_function(_ENG, "test_kernel_equals_numpy_path",
                                          r"assert_allclose\(b, a, rtol=0, atol=(\S+)\)"),
                       *_in_test_function(_ENG, "test_kernel_pure_python_equals_compiled",
                                          r"rtol=0, atol=(\S+)\)$")),
              "test_kernel_equals_numpy_path, test_kernel_pure_python_equals_compiled"),
        Input(r"permuting\s+rules changes nothing \((\S+)\)",
              lambda: _in_test_function(_ENG, "test_permuting_rules_changes_nothing",
                                        r"rtol=0, atol=(\S+)\)$"),
              "test_permuting_rules_changes_nothing's tolerance"),
    ),

    "sweeps.md": (
        Input(r"\| (1) to (10 000 000) cases \|[^\n]*\n\| `seed` \| seed of the sweep \| integer, "
              r"(0) to (2)\*\*(128) - (1) \|[^\n]*\n[^\n]*\n\| `workers` \|[^\n]*\| (1) to (\d+) \|"
              r"[\s\S]*?\| 0 < t <= (\d+) \|\n[^\n]*~(0\.25) s of work per chunk, measured\) \| "
              r"(1) to (100 000) \|",
              lambda: (1, _sweep_limits()[0], 0, 2, 128, 1, 1, *_sweep_limits()[1:3],
                       *_sweep_engine(), 1, _sweep_limits()[3]),
              "gncbench.sweep.arguments: MAX_CASES, MAX_WORKERS, MAX_CONNECT_TIMEOUT, "
              "MAX_CHUNK; engine.TARGET_CHUNK_SECONDS (the seed's 2**128 - 1 is MAX_SEED)"),
        Input(r"after (\d+) restarts of the local pool", lambda: (_pool_restarts(),),
              "gncbench.sweep.backends.MAX_POOL_RESTARTS"),
        Input(r"or (\d+) worker\s+deaths on Dask \(its `allowed-failures`\)",
              lambda: (_dask_allowed_failures(),),
              "Dask's default distributed.scheduler.allowed-failures"),
        Input(r"a random (\d+)-state closed loop per sample", lambda: (_demo_states(),),
              "gncbench.sweep.demo.DEMO_STATES"),
        Input(r"`connect_timeout` \(default (\d+) s;", lambda: (_connect_timeout(),),
              "gncbench.sweep.arguments.DEFAULT_CONNECT_TIMEOUT"),
        Input(r"built by NumPy, (\d+) million in well under", lambda: (_sweep_limits()[0] / 1e6,),
              "gncbench.sweep.arguments.MAX_CASES"),
        Input(r"per worker in flight, each about (\S+) s of work\)", _sweep_engine,
              "gncbench.sweep.engine.TARGET_CHUNK_SECONDS"),
        Input(r"the cases done are one bit each \((\S+) MB for (\d+) million\)", _done_bitmap_mb,
              "the bitmap of store.IndexSet at MAX_CASES, and MAX_CASES"),
        Input(r"start the scheduler \(port (\d+) by default\)", lambda: (_dask_default_port(),),
              "distributed.Scheduler.default_port"),
        Input(r"a test bounds\s+the failure on a closed port with a (\d+) s timeout at (\d+) s\)",
              lambda: _in_test_function(
                  "sweep/test_sweep_dask.py",
                  "test_unreachable_scheduler_is_a_clear_error_within_the_timeout",
                  r"connect_timeout=(\S+), results_file", r"assert elapsed < (\S+)  #"),
              "test_unreachable_scheduler_is_a_clear_error_within_the_timeout"),
        Input(r"the exact probability is (\d+)/(\d+) for both groups: the damping stays positive "
              r"unless the\s+perturbation is below (\S+) %, which has probability (\S+)/(\d+)\.",
              _perturbed_pair_probability,
              "the uniform perturbation of the page's perturbed_pair example"),
    ),

    "cli.md": (
        _R12,
        Input(r"e\.g\. (0644) with umask (022)\)",
              lambda: (float(f"{0o666 & ~0o022:o}"), float(f"{0o022:o}")),
              "the mode 0666 & ~umask of the example umask (octal)"),
        Input(_Q_MAX, _q_at_mach_085, "q = gamma p M^2 / 2 of air at MACH_MAX and 1 or 4.5 atm"),
        Input(r"\| `tether --l0`, `--lf` \| (\S+) to (\S+) \(the user's length unit\)[^\n]*\n"
              r"\| `tether` ratio `lf/l0` \(solve, map, law\) \| 1/(\d+) to (\d+) [^\n]*\n"
              r"\| `tether --orbits` \| (\S+) to (\S+) \|[^\n]*\n"
              r"\| `tether --tol` \| (\S+) to (\S+) \|", _tether_ranges,
              "gncbench.tether: LENGTH_RANGE, RATIO_RANGE, ORBITS_RANGE, TOL_RANGE"),
        Input(r"\| `flutter --mach` \| (\S+) to (\S+) \|[^\n]*\n"
              r"\| `flutter --q-psf` \| 0 < q <= (10 000) psf \|[^\n]*\n"
              r"\| `flutter --speed-of-sound` \| (\d+) to (\d+) ft/s \|", _ranges,
              "the ranges of FlightCondition (MACH_MIN, MACH_MAX, Q_PSF_MAX, "
              "SPEED_OF_SOUND_RANGE_FTPS)"),
        Input(r"wing file (\d+) MiB \(`[^`]*`\), FCL file (\d+) MiB \(`[^`]*`\), CSV (\d+) MiB"
              r"[^|]*?at most (\d+) rules", _file_limits_mib,
              "WING_FILE_MAX_BYTES, FCL_FILE_MAX_BYTES, CSV_MAX_BYTES, MAX_RULES"),
        Input(r"subnormal lengths \((\S+)\) would give J = (\d+) and no tau_f, huge ones "
              r"\((\S+)\) overflow", _length_extremes,
              "the example lengths outside LENGTH_RANGE and J's factor l^2 at the small one"),
        Input(r"\(a = (\S+) ft/s at Mach 0\.77, 225 psf would be (\S+) slug/ft\^3\)",
              _density_at_tiny_a, "FlightCondition.density_slugft3 at the max-q point, scaled "
              "as 1/a^2 from the lowest speed of sound accepted"),
    ),

    "README.md": (
        Input(r"Python >= (\S+)\)", _requires_python, "pyproject.toml: requires-python"),
    ),
    "flutter_plant.md": (
        _R12,
        Input(_Q_MAX, _q_at_mach_085, "q = gamma p M^2 / 2 of air at MACH_MAX and 1 or 4.5 atm"),
        Input(r"shocks on the 12 % thick section, above Mach (\S+)\)", lambda: _ranges()[1:2],
              "MACH_MAX"),
        Input(r"wing, (\d+) in chord, (\d+) in span", _chord_span_in,
              "the published planform (PUBLISHED.chord, .span)"),
        Input(r"Mach outside (\S+)-(\S+) \(the model is subsonic, not transonic\), a dynamic "
              r"pressure\s+outside 0 < q <= (10 000) psf[^$]*?a speed of sound outside\s+"
              r"(\d+)-(\d+) ft/s", _ranges,
              "the ranges of FlightCondition (MACH_MIN, MACH_MAX, Q_PSF_MAX, "
              "SPEED_OF_SOUND_RANGE_FTPS)"),
        Input(r"\((\d+) chordwise x (\d+)\s+spanwise boxes[^$]*?covers Mach (\d+)-(\S+) "
              r"\((\d+) values\) and reduced frequency (\d+)-(\S+) \((\d+)\s+values\)",
              _mesh_and_table, "the default Mesh and the shipped table's grid"),
        Input(r"the hinge line at (\d+) % chord and the control-surface edges\s+at (\d+) % and "
              r"(\d+) % of the span", _flap_geometry,
              "the control surface of DEFAULT_ASSUMPTIONS"),
        Input(r"wind-off frequencies of (\S+) Hz and (\S+) Hz against the measured (\S+) Hz "
              r"and\s+(\S+) Hz", _wind_off_hz,
              "sqrt(k/m) of the published data, and the measured frequencies"),
        Input(r"Static unbalance (\d+) \(", lambda: (_wing()[1].static_unbalance,),
              "WingAssumptions.static_unbalance"),
        Input(r"Structural damping (\S+) of critical in both modes",
              lambda: (_wing()[1].damping_ratio_plunge,), "WingAssumptions.damping_ratio_*"),
        Input(r"Control surface: (\d+) % chord, (\d+)-(\d+) % of the span",
              lambda: (100 * _wing()[1].flap_chord_fraction, *_flap_geometry()[1:]),
              "the control surface of DEFAULT_ASSUMPTIONS"),
        Input(r"of the span \(about (\d+) % in the literature;",
              lambda: (_flap_geometry()[2] - _flap_geometry()[1],),
              "the span fraction of DEFAULT_ASSUMPTIONS's control surface (sized as the "
              "literature's)"),
        Input(r"\(`mass = true` is refused, not read as (\d+)\)", lambda: (float(True),),
              "float(True): the number a boolean would be read as"),
        Input(r"shocks on the (\d+) % thick section", _naca_thickness,
              "the NACA 0012 section of the shipped flutter data (calibration.DATA_FILE)"),
        Input(r"Actuator: second order, (\d+) Hz, damping (\S+) \(assumed\)",
              lambda: (_wing()[1].actuator_natural_frequency_hz,
                       _wing()[1].actuator_damping_ratio),
              "WingAssumptions.actuator_*"),
    ),
}
"""Per page: inputs and definitions written in prose, each checked against the code."""


# ------------------------------------------------------------------ (b) non-result kinds

def _grid() -> tuple[set[float], set[float]]:
    from gncbench.flutter import DESIGN_POINTS

    return ({p.mach for p in DESIGN_POINTS.points}, {p.q_psf for p in DESIGN_POINTS.points})


@dataclass(frozen=True)
class Kind:
    """A kind of number that is not a result: a pattern whose group 1 (or whole match) is
    the number's context, a test on the number itself, and the reason."""

    pattern: str
    reason: str
    accepts: Callable[[str], bool] = lambda tok: True
    flags: int = re.M


_REF = (r"(?:Eqs?\.|Equations?|Figs?\.|Figures?|Tables?|Sections?|Secs?\.|Refs?\.|Appendix|"
        r"issues?|item)")
KINDS: tuple[Kind, ...] = (
    Kind(_REF + r"\s*\(?\d+[a-z]?\)?(?:\s*(?:-|,|and|to|or)\s*\(?\d+[a-z]?\)?)*",
         "a reference to an equation, figure, table or section of the notes, or an issue"),
    Kind(r"\((\d{1,2}[a-f]?)\)|\((\d{1,2}[a-f]?)-(\d{1,2}[a-f]?)\)|\((\d{1,2}[a-f]?), as printed",
         "an equation label of the notes ((1b), (8)-(10))"),
    Kind(r"\^\(?-?\d+(?:/\d+)?\)?|\b1/(?=[a-zA-Z(\d])|(?<=[a-zA-Z])\d(?![\w.])",
         "a unit exponent or the 1 of a reciprocal unit (ft^2, 1/s, m/s^2, x2)"),
    Kind(r"^\s*(?:[-*] )?\d+\.(?=\s)", "a list ordinal"),
    Kind(r"\b(?:max|min)\((\d+), |[-+] (1)\)|\[(0), (1)\]|\b(0) <=? \w+ <=? (1)\b|"
         r"\b(0) < \w+ <=|\bsamples - (1)\b",
         "a constant of a written formula or interval (max(0, a + b - 1), [0, 1])"),
    Kind(r"\b(?:Python|NumPy|SciPy|version|v)\s*\d+(?:\.\d+)+(?:\s*or newer)?",
         "a version number"),
    Kind(r"\b(?:TP|TM|CR|NASA|AIAA|AGARD)[- ]\d[\d-]*\d\b|\((?:19|20)\d\d\)|"
         r"\b(?:19|20)\d\d(?=[),.;])(?<=(?:, |\. | \()(?:19|20)\d\d)",
         "a report number or a year of the cited literature"),
    Kind(r"\]\([^)]*\)|https?://\S+", "a link target"),
    Kind(r"\b[A-Z][A-Za-z]+ ((?:1[6-9]|20)\d\d)\b", "a year of the cited literature after its "
         "author (Hill 1878, Brown, Cai and DasGupta 2001)"),
    Kind(r"\b[A-Z][A-Za-z. ]+ (\d+) \(((?:1[6-9]|20)\d\d)\)\.?$|\bTM X-(\d+)",
         "a volume and year, or a report number, of a reference"),
    Kind(r"\bMach (\d\.\d+)(?:(?:-| and )(\d\.\d+))?",
         "a Mach number of the design grid naming a point (or two: Mach 0.50-0.70, Mach 0.50 "
         "and 0.60)", lambda tok: float(tok) in _grid()[0]),
    Kind(r"\b(\d+)(?:-| and )(\d+) psf|\b(\d+) psf",
         "a dynamic pressure of the design grid naming a point (or the ends of a run of them: "
         "175-225 psf)", lambda tok: float(tok) in _grid()[1]),
    Kind(r"^\| Mach \\ q psf \|.*$", "a dynamic pressure of the design grid heading a column",
         lambda tok: float(tok) in _grid()[1]),
)


def _n_points() -> int:
    from gncbench.flutter import DESIGN_POINTS

    return len(DESIGN_POINTS.points)


def _n_rules() -> int:
    from gncbench.flutter.controllers.fuzzy.rules import TABLE1

    return sum(len(row) for row in TABLE1.values())


def _exit_statuses() -> set[int]:
    from gncbench.cli._signals import EXIT_TERMINATED
    from gncbench.cli.main import EXIT_INPUT, EXIT_NOT_CONVERGED, EXIT_OK

    return {EXIT_OK, 1, EXIT_INPUT, EXIT_NOT_CONVERGED, 128 + 2, EXIT_TERMINATED}


KINDS += (
    Kind(r"\b(\d+)(?:-point| design points| points| flight conditions| design conditions)\b|"
         r"\bof (\d+)\b|\b\d+/(\d+)\b|\ball (\d+)\b",
         "the number of design points of the code's grid (DESIGN_POINTS)",
         lambda tok: int(tok) == _n_points()),
    Kind(r"\b(\d+)(?:-rule| rules\b)", "the number of rules of the note's Table 1 (TABLE1)",
         lambda tok: int(tok) == _n_rules()),
    Kind(r"\b[Ee]xit(?:\s+with)?\s+status\s+(?:\*\*)?(\d+)|\b(\d+) for a non-converged solve\b|"
         r"\bexits (\d+)\b|\band (\d+) for (?:a )?(?:non-converged|a "
         r"solve)|\bexit (\d+)\b|\(Ctrl-C:\s+, (\d+)\)|\bexit status\s+(\d+)",
         "an exit status of the command line (gncbench.cli.main.EXIT_*)",
         lambda tok: int(tok) in _exit_statuses()),
    Kind(r"\bNACA \d{4}|\bR-\d+a?\b|\bSF6\b|\bIEC \d+-\d+|\bGPL[- ]\d(?:\.\d)?(?:-or-later)?"
         r"(?: or \d)?|\bUTF-8|\bSHA-256|\b(?:float|int)\d\d",
         "a name with a number in it (a section, a gas, a standard, a licence, an encoding)"),
    Kind(r"\b(\d+(?:\.\d+)?) (?:min|s|ms)(?: (\d+) s)?(?= on (?:the |two |a )?(?:\d-core|\d "
         r"|shared|same|two|idle|loaded))|\btook (\d+(?:\.\d+)?) (?:min|s)\b|"
         r"\bload average (\d+(?:\.\d+)?)(?:(?:-| to )(\d+(?:\.\d+)?))?|"
         r"\b(\d)(?:-core| cores| shared cores| CPUs)\b",
         "a run time stated with its machine and load, the load average, the machine's cores "
         "(measured, not reproducible by a test; tests/test_docs_times.py checks that README "
         "and index state them)"),
    Kind(r"\b(?:\d+(?:\.\d+)?|l0) -> (?:\d+(?:\.\d+)?)\b",
         "a tether case label l0 -> lf (the case's inputs)"),
)

KINDS += (  # PAGES: tether.md, fuzzy.md, sweeps.md
    Kind(r"(?:\b(?:theta|theta_dot|q|p|l_dot)|\(A\^2/2 \+ p_t\))(?: = (?:theta_dot|p))* = "
         r"(0)(?![\w.])|\bH\* = (0) reads\b",
         "the zero of a boundary or end condition (theta = theta_dot = 0, q = p = 0, "
         "l_dot = 0, H* = 0 at the ends)", lambda tok: tok == "0"),
    Kind(r"\bl_dot\((0)\+\)", "the argument of a one-sided limit (l_dot(0+), just after the "
         "start)", lambda tok: tok == "0"),
    Kind(r"\((1) \+ \|f\|\)|\b1/(2) int\b|\bl_ref = (1) L\b",
         "a constant of a written formula or unit (1 + |f|, the 1/2 of the energy form "
         "1/2 int |v|^2, the reference length l_ref = 1 L)"),
    Kind(r"\bbounded sum reaches (1)\b|\bactivated sets add up to more than (1)\b",
         "the membership grade 1, the top of [0, 1] where a bounded sum is capped",
         lambda tok: tok == "1"),
    Kind(r"\bpyfuzzylite (\d+) requires NumPy < (\d+)\b",
         "the major versions of another library and of its NumPy requirement"),
    Kind(r"\bprobabilities near (0) or (1)\b", "the ends of the range of a probability"),
)

def _in_speed_of_sound_range(tok: str) -> bool:
    from gncbench.flutter.model.conditions import SPEED_OF_SOUND_RANGE_FTPS

    lo, hi = SPEED_OF_SOUND_RANGE_FTPS
    return lo <= float(tok) <= hi


KINDS += (  # PAGES: flutter_controllers.md, flutter_plant.md, cli.md
    Kind(r"\bloop gains above/below (1)\b",
         "the nominal loop-gain factor 1 from which the gain margins are measured (a definition)",
         lambda tok: tok == "1"),
    Kind(r"\bMIL-F-8785C above (\d+) ft\b",
         "the altitude above which the cited standard gives its scale length (MIL-F-8785C)"),
    Kind(r"\bSF6 about (\d+)|\bR-134a about (\d+)|\bair (\d+)-(\d+) ft/s",
         "a speed of sound of a test gas, cited as the reason of the speed-of-sound range and "
         "inside it (handbook values: test_cited_speeds_of_sound_are_ideal_gas_values)",
         _in_speed_of_sound_range),
)


KINDS += (  # PAGES: flutter_fuzzy.md
    Kind(r"\bNS, Z, PS peaking at -\s+, (0), |\buniverses \(\s+\) contain (0), the equilibrium\b",
         "zero as the equilibrium of the plant's states, where the symmetric input partitions "
         "centre their Z term (a definition)", lambda tok: tok == "0"),
    Kind(r"\bthe\s+classical \+-(6) dB, (45) deg requirement",
         "the classical gain and phase margin requirement of the literature (6 dB, 45 deg), "
         "cited for comparison", lambda tok: tok in ("6", "45")),
)


def test_the_zero_and_classical_margin_kinds_name_only_their_constants():
    """The flutter_fuzzy.md kinds: the Z term's 0, the universes' 0 and the classical 6 dB /
    45 deg; any other number in the same words stays a number to check."""
    text = ("Triangles NS, Z, PS peaking at -`small`, 0, `small`; and NS, Z, PS peaking at "
            "-`small`, 0.3, `small`. Input universes (`RANGE`) contain 0, the equilibrium; "
            "universes (`RANGE`) contain 1, the equilibrium. Half the classical +-6 dB, 45 deg "
            "requirement; the classical +-7 dB, 40 deg requirement.\n")
    kept = not_of_a_kind(text)
    assert kept == ["0.3", "1", "7", "40"]


_OPTION = re.compile(r"--(?:samples|seed|seeds|popsize|maxiter|nm-maxiter|min-influence|"
                     r"match-flutter-data|order|repeat|n|workers)[ =]([\d.,]+)")

ECHO = Kind(r"\b(\d+) (?:accepted )?samples\b|\bsame seed \(?(\d+)|\bseed (\d+)\b|"
            r"\btolerance (\d\.\d+)\b|\bpopsize (\d+)|\b(\d+) generations|"
            r"\b(\d+) Nelder-Mead iterations|\bR_min = (\d+(?:\.\d+)?)",
            "a command option's value echoed in prose (the same value follows the option in a "
            "command of the page)")


def _options(text: str) -> set[str]:
    """The values of the options of the page's commands (code blocks and inline code)."""
    code = re.findall(r"```.*?```|`[^`]*`", text, re.S)
    return {v for c in code for m in _OPTION.finditer(c) for v in m.group(1).split(",") if v}


def kind_spans(text: str) -> list[tuple[Span, str, Callable[[str], bool]]]:
    return list(_kind_spans(text))


@functools.cache
def _kind_spans(text: str) -> tuple[tuple[Span, str, Callable[[str], bool]], ...]:
    """:func:`kind_spans` of ``text`` (computed once per text: :data:`KINDS` are constants)."""
    masked = prose(text)
    out = []
    options = _options(text)
    echo = Kind(ECHO.pattern, ECHO.reason,
                lambda tok: tok in options or any(float(tok) == float(o) for o in options
                                                  if re.fullmatch(r"\d+(?:\.\d+)?", o)))
    for k in (*KINDS, echo):
        for m in compiled(k.pattern, k.flags).finditer(masked):
            spans = [m.span(g) for g in range(1, m.re.groups + 1) if m.group(g) is not None]
            for span in spans or [m.span()]:
                out.append((span, k.reason, k.accepts))
    return tuple(out)


def _of_a_kind(t: Token, kinds: list[tuple[Span, str, Callable[[str], bool]]]) -> bool:
    return any(s <= t.start and t.end <= e and ok(t.text) for (s, e), _, ok in kinds)


def not_of_a_kind(text: str) -> list[str]:
    """The number tokens of ``text`` that no stated kind takes (the kinds' tests)."""
    kinds = kind_spans(text)
    return [t.text for t in tokens(text) if not _of_a_kind(t, kinds)]


GENERATED: dict[str, str] = {
    "assumptions.md": "the list `gncbench reproduce` writes, compared whole with what the "
                      "reproduction writes by tests/report/test_reproduce_e2e.py::"
                      "test_assumptions_page_matches_the_reproduction",
}
"""Pages whose whole text is a command's output, checked whole by the named test."""

BENCHMARKS: dict[str, tuple[str | tuple[str, str], ...]] = {
    "README.md": ("## Benchmarks",),
    "fuzzy.md": ("## Performance",),
    "sweeps.md": ("## Speed",),
    "tether.md": ("## Performance",),
    "index.md": ("## Reproducing both notes",),
    "cli.md": (("| where the commands live |", "\n"),),
    "flutter_fuzzy.md": ("## Speed",),
    "flutter_controllers.md": ("## Performance",),
    "flutter_robustness.md": ("## Speed",),
}
"""Benchmark sections: their numbers (times, rates and the settings they were measured with)
are a benchmark script's output on the machine and load the section states, which a test
cannot reproduce (tests/test_docs_times.py checks that the conditions are stated)."""


DERIVATIONS: dict[str, tuple[str | tuple[str, str], ...]] = {
    "tether.md": ("### Equations of motion (1), derived", "### Time transformation, (5) and (6)",
                  "### Canonical equations: where the print differs",
                  ("## The boundary-value problem", "### Numerical method")),
}
"""Sections that derive equations: their numbers are the equations' coefficients and the
boundary values, written in prose; the derivation itself is checked by sympy
(tests/tether/test_tether_sympy.py)."""


def benchmark_spans(page: str) -> list[Span]:
    """The benchmark sections of ``page``, and its references section (volumes, pages and
    years of the cited literature)."""
    text = PAGES[page].read_text(encoding="utf-8")
    out = []
    if "\n## References\n" in text:
        start = text.index("\n## References\n")
        out.append((start, start + len(ex.section(text, "## References\n"))))
    for heading in (*BENCHMARKS.get(page, ()), *DERIVATIONS.get(page, ())):
        start = text.index(heading[0] if isinstance(heading, tuple) else heading)
        body = ex.section(text, heading)
        if heading in BENCHMARKS.get(page, ()):
            assert "load" in body and ("core" in body or "machine" in body), (page, heading)
        out.append((start, start + len(body)))
    return out


# ------------------------------------------------------------------ (c) the gap

KNOWN_GAPS: dict[str, int] = {
}
"""Per page, the numbers neither checked nor of a non-result kind (asserted exactly: lower a
count when a number gets its check; a page not listed has none). The uncovered numbers are
printed with their lines by ``pytest tests/test_docs_number_coverage.py -s``."""


EXPENSIVE_ONLY: dict[str, int] = {
}
"""Per page, the numbers checked **only** by an ``expensive`` Source: they count as checked
above, but their check runs only with ``GNCBENCH_DOCS_EXPENSIVE=1``, not in the slow suite
(asserted exactly, as KNOWN_GAPS; a page not listed has none). The 1000-sample robustness
runs and the six-times-budget envelope designs are checked in the slow suite from their
stored outputs (``Source.recorded``, ``Source.stored``), so none is listed."""


def uncovered(page: str, expensive: bool = True) -> list[Token]:
    """The numbers of ``page`` neither checked nor of a stated kind (with
    ``expensive=False``, the numbers only an expensive Source checks count as unchecked)."""
    text = PAGES[page].read_text(encoding="utf-8")
    if page in GENERATED:
        return []
    return list(_uncovered(page, text, expensive))


def _within(spans: list[Span]) -> Callable[[int, int], bool]:
    """``inside(a, b)``: some span ``(s, e)`` of ``spans`` has ``s <= a`` and ``b <= e`` (the
    spans sorted by start, with the running largest end: one bisection per token)."""
    ordered = sorted(spans)
    starts = [s for s, _ in ordered]
    ends = list(itertools.accumulate((e for _, e in ordered), max))

    def inside(a: int, b: int) -> bool:
        k = bisect.bisect_right(starts, a)
        return k > 0 and ends[k - 1] >= b
    return inside


@functools.cache
def _uncovered(page: str, text: str, expensive: bool) -> tuple[Token, ...]:
    """:func:`uncovered` of ``page`` whose text is ``text`` (computed once per text: the
    three tests of a page ask for it)."""
    inside = _within(checked_spans(page, expensive) + benchmark_spans(page))
    kinds = kind_spans(text)
    out = []
    for t in tokens(text):
        if inside(t.start, t.end):
            continue
        if _of_a_kind(t, kinds):
            continue
        out.append(t)
    return tuple(out)


def expensive_only(page: str) -> list[Token]:
    """The numbers of ``page`` that only an expensive Source checks."""
    full = {(t.start, t.end) for t in uncovered(page)}
    return [t for t in uncovered(page, expensive=False) if (t.start, t.end) not in full]


def _report(page: str, loose: list[Token]) -> str:
    lines = PAGES[page].read_text(encoding="utf-8").splitlines()
    rows = [f"  {page}:{t.line}: {t.text!r} in {lines[t.line - 1].strip()[:100]!r}"
            for t in loose]
    return f"{page}: {len(loose)} uncovered numbers\n" + "\n".join(rows)


@pytest.mark.parametrize("page", list(PAGES))
def test_every_number_is_checked_or_of_a_stated_kind(page):
    loose = uncovered(page)
    print(_report(page, loose))
    assert len(loose) == KNOWN_GAPS.get(page, 0), _report(page, loose)


@pytest.mark.parametrize("page", list(PAGES))
def test_inputs_are_the_codes_constants(page):
    text = PAGES[page].read_text(encoding="utf-8")
    from docs_commands import same_number

    for inp in INPUTS.get(page, ()):
        docs = find_once(inp.doc, text, page).groups()
        got = inp.value()
        assert len(docs) == len(got), (inp.doc, docs, got)
        bad = [(d, g) for d, g in zip(docs, got, strict=True)
               if not same_number(d.replace(" ", ""), repr(float(g)))]
        assert not bad, (inp.doc, inp.reason, bad)


@pytest.mark.parametrize("page", list(PAGES))
def test_numbers_checked_only_by_expensive_sources_are_counted(page):
    only = expensive_only(page)
    print(_report(page, only).replace("uncovered numbers", "numbers checked only by an "
                                      "expensive Source (GNCBENCH_DOCS_EXPENSIVE=1)"))
    assert len(only) == EXPENSIVE_ONLY.get(page, 0), _report(page, only)


def test_within_is_the_brute_force_containment():
    """The bisection of :func:`_within` answers as the scan over every span."""
    rng = random.Random(7)
    for _ in range(40):
        spans = [(a, a + rng.randint(0, 20))
                 for a in (rng.randint(0, 100) for _ in range(rng.randint(0, 8)))]
        inside = _within(spans)
        for a in range(0, 125, 3):
            for b in range(a, a + 25, 2):
                assert inside(a, b) == any(s <= a and b <= e for s, e in spans), (spans, a, b)


def test_known_gaps_name_pages():
    assert set(KNOWN_GAPS) <= set(PAGES) and set(EXPENSIVE_ONLY) <= set(PAGES)


def test_the_tokeniser_leaves_out_code_and_finds_prose():
    text = ("Stable at 19 of 24 (Eq. (9), Fig. 3).\n```bash\ngncbench x --samples 1000\n```\n"
            "1. `--seed 7` gives 0.25 1/s^2 at Mach 0.5, 100 psf and 110 psf.\n\n"
            "    x = 3 y                (5)\n")
    toks = [t.text for t in tokens(text)]
    assert toks == ["19", "24", "9", "3", "1", "0.25", "1", "2", "0.5", "100", "110"]
    assert [t.text for t in tokens("range +-0.02219 rad, -3 % and 2.5e-4, -1.5 +- 0.65j.")] == [
        "0.02219", "-3", "2.5e-4", "-1.5", "0.65"]
    kept = not_of_a_kind(text)
    # "of 24" is the grid's count; 110 psf is not a design point: it stays a number to check
    assert kept == ["19", "0.25", "110"]


def test_an_unchecked_number_is_counted(monkeypatch):
    """A number added to a page without a check is uncovered; one inside a declared
    Number's capture, or of a stated kind, is not."""
    page = "flutter_plant.md"
    text = PAGES[page].read_text(encoding="utf-8")
    before = len(uncovered(page))
    added = text.replace("## Diagnostics", "The model flutters at 123.4 psf.\n\n## Diagnostics")

    class Page:
        name = page

        @staticmethod
        def read_text(encoding="utf-8"):
            return added

    monkeypatch.setitem(PAGES, page, Page)
    monkeypatch.setitem(ex.PAGES, page, Page)
    loose = uncovered(page)
    assert len(loose) == before + 1
    assert [t.text for t in loose].count("123.4") == 1


def test_an_input_that_differs_from_the_code_fails():
    inp = INPUTS["flutter_plant.md"][-1]  # actuator 25 Hz, damping 0.7
    from docs_commands import same_number

    wrong = "Actuator: second order, 26 Hz, damping 0.7 (assumed)"
    docs = find_once(inp.doc, wrong, "page").groups()
    assert not all(same_number(d, repr(float(g))) for d, g in zip(docs, inp.value(), strict=True))


def test_an_echoed_option_needs_its_command():
    """"1000 samples" is an option's value only where a command of the page passes it."""
    text = "Two runs of 1000 samples and one of 500 samples.\n```\ngncbench x --samples 1000\n```\n"
    kept = not_of_a_kind(text)
    assert kept == ["500"]


def test_a_run_of_design_points_names_grid_values_only():
    """"175-225 psf" and "Mach 0.50-0.70" name design points; an end off the grid stays a
    number to check."""
    text = "At Mach 0.50 at 175-226 psf and Mach 0.50-0.65, and 125 and 200 psf.\n"
    kept = not_of_a_kind(text)
    assert kept == ["226", "0.65"]


def test_condition_zeros_and_formula_constants_hide_no_result():
    """The zeros of written end conditions and the constants of written formulas
    (tether.md) are not results; a value beside the same symbols, or a zero of a result,
    stays a number to check."""
    text = ("At rest (theta = theta_dot = 0) the run gave J = 0 and theta = 0.5, H* = 0 reads "
            "l = 0, l_dot(0+) = 4.17 and l_dot(1+); the energy 1/2 int |v|^2 and 3/2 int, "
            "(1 + |f|) and (2 + |f|), l_ref = 1 L and l_ref = 2 L.\n")
    kept = not_of_a_kind(text)
    assert kept == ["0", "0.5", "0", "4.17", "1", "3", "2", "2", "2"]


def test_membership_cap_version_and_probability_kinds_hide_no_result():
    """The grade 1 a bounded sum is capped at, another library's versions and a
    probability's range ends (fuzzy.md, sweeps.md) are not results; the same words before
    another number leave it to check."""
    text = ("Where a bounded sum reaches 1 and a bounded sum reaches 0.8, the activated sets add "
            "up to more than 1 or to 2; pyfuzzylite 8 requires NumPy < 2, it needs 8 s; for "
            "probabilities near 0 or 1 and P near 0.9.\n")
    kept = not_of_a_kind(text)
    assert kept == ["0.8", "2", "8", "0.9"]


def test_the_controller_and_plant_kinds_leave_results():
    """The kinds of flutter_controllers.md, flutter_plant.md and cli.md take only their
    definition, standard or cited gas: a result beside them stays a number to check."""
    text = ("The gain margins are the loop gains above/below 1 (a 1 % loss), MIL-F-8785C above "
            "2000 ft (2000 ft/s), SF6 about 440 and R-134a about 3000, air 1000-1200 ft/s and "
            "air at 1100 ft/s.\n")
    kept = not_of_a_kind(text)
    assert kept == ["1", "2000", "3000", "1100"]


def test_cited_speeds_of_sound_are_ideal_gas_values():
    """The test gases' speeds of sound that flutter_plant.md and cli.md cite as the reason of
    the speed-of-sound range are, within 3 %, the ideal-gas ``a = sqrt(gamma R T / M)`` at
    295 K (molar masses; gamma = cp / (cp - R) of the ideal gas at 298 K, cp 97.0, 72.4 and
    86.6 J/(mol K) for SF6, R-12 and R-134a: NIST-JANAF and the NIST Chemistry WebBook), and
    air's range holds dry air (gamma 1.4, 287.05 J/(kg K)) from 0 to 50 C."""
    import math

    from gncbench.units import FT

    r_u = 8.314462618
    gases = {"SF6": (0.146055, 97.0), "R-12": (0.120914, 72.4), "R-134a": (0.102032, 86.6)}
    ideal = {g: math.sqrt(cp / (cp - r_u) * r_u * 295.0 / m) / FT
             for g, (m, cp) in gases.items()}
    air = [math.sqrt(1.4 * 287.05 * t) / FT for t in (273.15, 323.15)]
    for page in ("flutter_plant.md", "cli.md"):
        m = find_once(r"SF6 about (\d+), R-12\s+about (\d+), R-134a about (\d+),\s+air "
                      r"(\d+)-(\d+) ft/s", PAGES[page].read_text(encoding="utf-8"), page)
        cited = [float(v) for v in m.groups()]
        for g, v in zip(gases, cited[:3], strict=True):
            assert v == pytest.approx(ideal[g], rel=0.03), (page, g, v, ideal[g])
        assert cited[3] <= air[0] < air[1] <= cited[4], (page, cited, air)
