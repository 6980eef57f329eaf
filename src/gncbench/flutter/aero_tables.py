"""Tabulated generalised aerodynamic forces ``Q(M, k)``: the shipped table, the cache, the build.

The doublet-lattice method (:mod:`gncbench.flutter.dlm`) is run once per wing geometry over a
Mach x reduced-frequency grid; the result is an :class:`AeroTable`. The benchmark wing's table
is shipped as package data (``gncbench/data/aero_bact.npz``) and read by every normal command,
so PanelAero is never imported at run time. A user's own wing geometry is built once on first
use, with a progress bar, and cached outside the package (:func:`cache_dir`), keyed by the
geometry and the mesh. ``gncbench flutter build-aero`` regenerates the shipped table.

Hand-written: a table of NumPy arrays in one ``.npz`` file (no pickles), read with
``allow_pickle=False``; the metadata is a JSON string inside it.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import os
import sys
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .._io import atomic_write
from .._validate import check_range
from ..errors import InputError
from .dlm import DEFAULT_MESH, Mesh, PlanformGeometry

__all__ = [
    "SHIPPED_TABLE",
    "TABLE_MACHS",
    "TABLE_REDUCED_FREQUENCIES",
    "AeroTable",
    "build_table",
    "cache_dir",
    "load_table",
    "shipped_table",
    "table_for",
]

TABLE_MACHS: tuple[float, ...] = (0.0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85)
"""Mach numbers of the shipped table (-): the model's range 0-0.85, denser where the design
points and the flutter data lie (0.5-0.82) and the forces change fastest with Mach."""

TABLE_REDUCED_FREQUENCIES: tuple[float, ...] = (
    0.0, 0.01, 0.02, 0.03, 0.045, 0.06, 0.08, 0.1, 0.13, 0.16, 0.2, 0.25, 0.3, 0.35, 0.4,
    0.45, 0.5,
)
"""Reduced frequencies ``k = omega b / U`` of the shipped table (-): the flutter mode sits at
k 0.03-0.06, the actuator's 25 Hz at k 0.1-0.3 over the design points; dense at low k."""

SHIPPED_TABLE: str = "aero_bact.npz"
"""File name of the benchmark wing's table in the package data."""

_FORMAT = 1


@dataclass(frozen=True, eq=False)
class AeroTable:
    """Generalised aerodynamic forces of one wing over a Mach x reduced-frequency grid.

    Attributes
    ----------
    geometry : PlanformGeometry
        The wing (m).
    mesh : Mesh
        Doublet-lattice box counts on the half span.
    machs : ndarray, shape (n_mach,)
        Mach numbers (-), increasing.
    reduced_frequencies : ndarray, shape (n_k,)
        ``k = omega b / U`` (-), increasing, the first one 0.
    q : ndarray, shape (n_mach, n_k, 3, 3), complex
        ``F = q_dyn Q xi``, ``xi = [h, theta, delta]`` (m, rad, rad), forces (N, N m, N m).
    source : str
        What computed it (method and library version).
    """

    geometry: PlanformGeometry
    mesh: Mesh
    machs: NDArray[np.float64]
    reduced_frequencies: NDArray[np.float64]
    q: NDArray[np.complex128]
    source: str

    def __post_init__(self) -> None:
        m, k, q = self.machs, self.reduced_frequencies, self.q
        if q.shape != (m.size, k.size, 3, 3):
            raise InputError("q", q.shape, f"shape ({m.size}, {k.size}, 3, 3)")
        if k.size < 2 or k[0] != 0.0 or np.any(np.diff(k) <= 0):
            raise InputError("reduced_frequencies", k, "increasing, starting at 0")
        if np.any(np.diff(m) <= 0):
            raise InputError("machs", m, "increasing")

    def to_bytes(self) -> bytes:
        """The table as the bytes of an ``.npz`` file (arrays and JSON metadata)."""
        meta = {"format": _FORMAT, "geometry": asdict(self.geometry), "mesh": asdict(self.mesh),
                "source": self.source}
        buf = io.BytesIO()
        np.savez_compressed(buf, machs=self.machs, reduced_frequencies=self.reduced_frequencies,
                            q=self.q, meta=np.array(json.dumps(meta)))
        return buf.getvalue()

    @classmethod
    def from_bytes(cls, data: bytes) -> AeroTable:
        """Read a table written by :meth:`to_bytes`.

        Parameters
        ----------
        data : bytes
            The ``.npz`` file's content.
        """
        with np.load(io.BytesIO(data), allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            if meta.get("format") != _FORMAT:
                raise InputError("table", meta.get("format"), f"format {_FORMAT}")
            return cls(PlanformGeometry(**meta["geometry"]), Mesh(**meta["mesh"]),
                       np.array(z["machs"]), np.array(z["reduced_frequencies"]),
                       np.array(z["q"]), str(meta["source"]))

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the table atomically to ``path`` (``.npz``).

        Parameters
        ----------
        path : path-like
            Target file.
        """
        return atomic_write(path, self.to_bytes())


def load_table(path: str | os.PathLike[str]) -> AeroTable:
    """Read an :class:`AeroTable` from an ``.npz`` file.

    Parameters
    ----------
    path : path-like
        File written by :meth:`AeroTable.save`.
    """
    return AeroTable.from_bytes(Path(path).read_bytes())


@functools.cache
def shipped_table() -> AeroTable:
    """The benchmark wing's table from the package data (read once per process)."""
    data = resources.files("gncbench").joinpath("data", SHIPPED_TABLE).read_bytes()
    return AeroTable.from_bytes(data)


def build_table(
    geometry: PlanformGeometry,
    mesh: Mesh = DEFAULT_MESH,
    machs: Sequence[float] = TABLE_MACHS,
    reduced_frequencies: Sequence[float] = TABLE_REDUCED_FREQUENCIES,
    *,
    progress: bool = True,
) -> AeroTable:
    """Run the doublet-lattice method over a grid (needs the ``aero`` extra).

    Parameters
    ----------
    geometry : PlanformGeometry
        The wing (m).
    mesh : Mesh
        Box counts on the half span.
    machs : sequence of float
        Mach numbers (-), increasing, in [0, 0.95].
    reduced_frequencies : sequence of float
        ``k = omega b / U`` (-), increasing from 0.
    progress : bool
        Show a progress bar on standard error.

    Returns
    -------
    AeroTable
    """
    from importlib.metadata import PackageNotFoundError, version

    from tqdm.auto import tqdm

    from .dlm import generalized_forces

    m = np.array([check_range("machs", x, 0.0, 0.95) for x in machs], dtype=float)
    k = np.array([check_range("reduced_frequencies", x, 0.0, 10.0)
                  for x in reduced_frequencies], dtype=float)
    with tqdm(total=m.size * k.size, desc="doublet lattice", unit="point", file=sys.stderr,
              disable=not progress) as bar:
        q = generalized_forces(geometry, m, k, mesh, progress=bar.update)
    try:
        ver = version("panelaero")
    except PackageNotFoundError:  # pragma: no cover
        ver = "unknown"
    return AeroTable(geometry, mesh, m, k, q, f"doublet lattice, PanelAero {ver}")


def cache_dir() -> Path:
    """Folder of the tables built for user geometries.

    ``$GNCBENCH_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/gncbench/aero``, else
    ``~/.cache/gncbench/aero``.
    """
    env = os.environ.get("GNCBENCH_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gncbench" / "aero"


def _cache_key(geometry: PlanformGeometry, mesh: Mesh) -> str:
    text = json.dumps({"g": asdict(geometry), "m": asdict(mesh), "machs": TABLE_MACHS,
                       "k": TABLE_REDUCED_FREQUENCIES, "format": _FORMAT}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


@functools.lru_cache(maxsize=8)
def table_for(geometry: PlanformGeometry, mesh: Mesh = DEFAULT_MESH, *,
              progress: bool = True) -> AeroTable:
    """The table of a geometry: the shipped one, a cached one, or a new build.

    Parameters
    ----------
    geometry : PlanformGeometry
        The wing (m).
    mesh : Mesh
        Box counts on the half span.
    progress : bool
        Progress bar on standard error if a table is built.

    Returns
    -------
    AeroTable

    Raises
    ------
    InputError
        If a new table is needed and the ``aero`` extra (PanelAero) is not installed.
    """
    ship = shipped_table()
    if ship.geometry == geometry and ship.mesh == mesh:
        return ship
    path = cache_dir() / f"{_cache_key(geometry, mesh)}.npz"
    if path.is_file():
        tab = load_table(path)
        if tab.geometry == geometry and tab.mesh == mesh:
            return tab
    tab = build_table(geometry, mesh, progress=progress)
    path.parent.mkdir(parents=True, exist_ok=True)
    tab.save(path)
    return tab
