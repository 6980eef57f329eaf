"""Per-case random streams: one reproducible generator per (seed, case index).

Each case of a sweep draws its random numbers from its own :class:`numpy.random.Generator`,
built from ``SeedSequence(entropy=seed, spawn_key=(index,))``. That is exactly the child
``SeedSequence(seed).spawn(n)[index]`` for any ``n > index`` (NumPy's documented spawning
scheme), so the stream of case ``i`` depends only on the seed and ``i``: not on the number of
cases, the order in which cases run, the chunking, the backend or the machine. Streams of
different cases are statistically independent (SeedSequence hashes the spawn key into the
state; NumPy's "Parallel random number generation" guide).

The bit generator is pinned to PCG64 (NumPy's default today) rather than taken from
``default_rng`` so that a change of NumPy's default cannot silently change the numbers.
"""

from __future__ import annotations

import numbers

import numpy as np

from ..errors import InputError

__all__ = ["MAX_SEED", "case_rng", "case_seed_sequence", "check_seed"]

#: Largest accepted seed: SeedSequence takes any non-negative integer; 128 bits is the size of
#: its pool and more than enough to name a study (a larger value would add no entropy).
MAX_SEED = 2**128 - 1


def check_seed(seed: object, parameter: str = "seed") -> int:
    """Return ``seed`` as an int in ``0 <= seed <= MAX_SEED``, else raise InputError.

    Integers are checked exactly (no conversion through float, which would round seeds
    above 2**53); booleans and non-integral numbers are refused.

    Parameters
    ----------
    seed : object
        The value to check (an integer).
    parameter : str
        Parameter name used in the error message.

    Returns
    -------
    int
        ``seed`` as an int.
    """
    if isinstance(seed, numbers.Integral) and not isinstance(seed, bool | np.bool_):
        value = int(seed)
        if 0 <= value <= MAX_SEED:
            return value
    raise InputError(parameter, seed, f"an integer 0 <= {parameter} <= 2**128 - 1")


def case_seed_sequence(seed: int, index: int) -> np.random.SeedSequence:
    """Return the SeedSequence of case ``index`` of a sweep seeded with ``seed``.

    Parameters
    ----------
    seed : int
        Seed of the sweep, ``0 <= seed <= MAX_SEED``.
    index : int
        Zero-based position of the case in the sweep's case list.

    Returns
    -------
    numpy.random.SeedSequence
        ``SeedSequence(entropy=seed, spawn_key=(index,))``.

    Examples
    --------
    >>> import numpy as np
    >>> child = np.random.SeedSequence(7).spawn(3)[2]
    >>> case_seed_sequence(7, 2).generate_state(2).tolist() == child.generate_state(2).tolist()
    True
    """
    return np.random.SeedSequence(entropy=seed, spawn_key=(index,))


def case_rng(seed: int, index: int) -> np.random.Generator:
    """Return the random generator handed to case ``index`` of a sweep seeded with ``seed``.

    Parameters
    ----------
    seed : int
        Seed of the sweep.
    index : int
        Zero-based position of the case in the sweep's case list.

    Returns
    -------
    numpy.random.Generator
        A PCG64 generator seeded by :func:`case_seed_sequence`.

    Examples
    --------
    >>> a = case_rng(1, 4).random()
    >>> b = case_rng(1, 4).random()
    >>> a == b
    True
    """
    return np.random.Generator(np.random.PCG64(case_seed_sequence(seed, index)))
