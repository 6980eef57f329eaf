"""A user's own wing from a TOML file.

The file has up to three tables, named after the parameter sets of :class:`~.wing.Wing`, whose
keys are the dataclass fields in their SI units (see :class:`~.wing.PublishedWingData`,
:class:`~.wing.WingAssumptions`, :class:`~.wing.AeroModel`); a missing key keeps the benchmark
wing's value, an unknown one is an error::

    [data]
    chord = 0.5            # m
    span = 1.0             # m, wall to tip
    mass = 90.0            # kg
    inertia_pitch = 4.0    # kg m^2
    stiffness_plunge = 40000.0   # N/m
    stiffness_pitch = 4000.0     # N m/rad

    [assumptions]
    flap_span_start = 0.4
    flap_span_end = 0.8
    damping_ratio_pitch = 0.002

A new geometry (chord, span, pitch axis, hinge line, control-surface span) needs its own
doublet-lattice table, built once with the ``aero`` extra and cached
(:func:`gncbench.flutter.model.aero_tables.table_for`).

Hand-written: the standard library's :mod:`tomllib` reads the file; the mapping onto the
frozen dataclasses, with their validation, is a few lines.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from types import MappingProxyType
from typing import Any

from gncbench._io import read_input_file
from gncbench.errors import InputError, InputTypeError
from gncbench.flutter.model.wing import DEFAULT_WING, Wing

__all__ = ["WING_FILE_MAX_BYTES", "load_wing", "wing_from_mapping"]

WING_FILE_MAX_BYTES: int = 1 << 20
"""Largest wing file read (1 MiB; a wing file is a few hundred bytes)."""

_TABLES = MappingProxyType({"data": "data", "assumptions": "assumptions", "aero": "aero"})


def wing_from_mapping(doc: dict[str, Any], base: Wing = DEFAULT_WING, *,
                      source: str = "wing file") -> Wing:
    """A :class:`Wing` from a mapping of the TOML layout (module docstring).

    Parameters
    ----------
    doc : dict
        Tables ``data``, ``assumptions``, ``aero`` of field names to values (SI).
    base : Wing
        Values of the keys not given.
    source : str
        What errors name as the origin (the file's path): ``<source> [table] key``.

    Returns
    -------
    Wing

    Raises
    ------
    InputError
        For an unknown table or key, or a value out of its range.
    """
    unknown = sorted(set(doc) - set(_TABLES))
    if unknown:
        raise InputError(source, unknown[0], "tables " + ", ".join(_TABLES))
    parts = {}
    for table, attr in _TABLES.items():
        current = getattr(base, attr)
        given = doc.get(table, {})
        if not isinstance(given, dict):
            raise InputError(f"{source} [{table}]", given, "a table")
        fields = {f.name: f for f in dataclasses.fields(current)}
        bad = sorted(set(given) - set(fields))
        if bad:
            raise InputError(f"{source} [{table}] key", bad[0], ", ".join(sorted(fields)))
        for key, value in given.items():  # TOML true/false is a bool, and bool is an int
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputTypeError(f"{source} [{table}] {key}", value,
                                     "an integer" if fields[key].type == "int" else "a number")
        try:
            parts[attr] = dataclasses.replace(current, **given)
        except InputError as exc:  # name the key and its file, not only the field
            key = exc.parameter if exc.parameter in fields else None
            where = f"{source} [{table}] {key}" if key else f"{source} [{table}]: {exc.parameter}"
            raise exc.renamed(where) from None
    return Wing(**parts)


def load_wing(path: str | os.PathLike[str], base: Wing = DEFAULT_WING) -> Wing:
    """Read a wing from a TOML file (module docstring).

    Parameters
    ----------
    path : path-like
        The file.
    base : Wing
        Values of the keys the file does not give.

    Returns
    -------
    Wing

    Raises
    ------
    InputError
        If the file cannot be read or parsed, or a value is invalid.
    """
    text = read_input_file(path, "--wing", WING_FILE_MAX_BYTES, "a readable UTF-8 TOML file")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("--wing", str(path), "a valid TOML file", str(exc)) from exc
    return wing_from_mapping(doc, base, source=str(path))
