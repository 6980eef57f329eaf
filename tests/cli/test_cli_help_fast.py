"""The names the flutter parsers print (``gncbench.cli._names``) are the library's own."""

from __future__ import annotations


def test_help_names_equal_the_library_constants():
    from gncbench.cli import _names
    from gncbench.flutter.evaluation import registry
    from gncbench.flutter.model import conditions
    from gncbench.flutter.studies import robustness

    assert _names.CONTROLLER_NAMES == registry.CONTROLLER_NAMES
    assert _names.NOTE_CONTROLLERS == robustness.NOTE_CONTROLLERS
    assert _names.DEFAULT_N_WORST == robustness.DEFAULT_N_WORST
    assert _names.MEDIA_NAMES == tuple(conditions.MEDIA)
    assert _names.SPEED_OF_SOUND_RANGE_FTPS == conditions.SPEED_OF_SOUND_RANGE_FTPS
    assert _names.Q_PSF_MAX == conditions.Q_PSF_MAX
    assert robustness.MAX_SAMPLES == __import__("gncbench.sweep.arguments",
                                                fromlist=["x"]).MAX_CASES


def test_lazy_sweep_names_resolve():
    import gncbench.sweep as sweep

    for name in sweep.__all__:
        assert getattr(sweep, name) is not None, name
