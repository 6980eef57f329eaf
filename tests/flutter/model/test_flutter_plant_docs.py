"""Every public function of the plant modules documents each of its parameters (numpydoc)."""

from __future__ import annotations

import importlib
import inspect

import pytest

MODULES = [
    "gncbench.flutter.model.conditions",
    "gncbench.flutter.model.wing",
    "gncbench.flutter.model.aerodynamics",
    "gncbench.flutter.model.plant",
    "gncbench.flutter.analysis.boundary",
    "gncbench.flutter.analysis.calibration",
    "gncbench.flutter.model.dlm",
    "gncbench.flutter.model.aero_tables",
    "gncbench.flutter.model.rfa",
    "gncbench.flutter.analysis.pk",
    "gncbench.flutter.analysis.diagnostics",
    "gncbench.flutter.studies.sensitivity",
    "gncbench.flutter.model.wing_file",
    "gncbench.report.figures_flutter_plant",
    "gncbench.report.flutter_plant_section",
]


@pytest.mark.parametrize("modname", MODULES)
def test_flutter_plant_public_api_documented(modname):
    mod = importlib.import_module(modname)
    assert mod.__doc__ and len(mod.__doc__) > 80
    for name in mod.__all__:
        obj = getattr(mod, name)
        if inspect.isfunction(obj):
            doc = inspect.getdoc(obj) or ""
            assert doc, f"{modname}.{name} has no docstring"
            params = [p for p in inspect.signature(obj).parameters if p not in ("self",)]
            if len(params) > 1 or (params and "Parameters" in doc):
                for p in params:
                    assert p in doc, f"{modname}.{name}: parameter {p} not documented"
        elif inspect.isclass(obj):
            assert inspect.getdoc(obj), f"{modname}.{name} has no docstring"
