"""Shared by the flutter tests: the synthetic plant of :mod:`flutter_linear_synth` is importable
from every subfolder."""

import sys
from pathlib import Path

_HERE = str(Path(__file__).parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)
