"""Seeds: what a seed is, and how one seed becomes many.

A seed is an integer in [0, 2**64) (the C library's ``uint64_t``); :func:`normalise` checks
one, or draws a fresh one from the operating system's entropy for ``None``. One base seed
gives every random choice of a run its own seed:

* :func:`derive_seed` (base, k): the k-th of the independent 63-bit seeds of a base seed,
  numpy's SeedSequence with k as its spawn key. Member k of a scan or an ensemble, gas k of
  an experiment, and a gas's own position and velocity seeds (:func:`derive_seeds` (seed, 2))
  are made so, so one base seed gives the same gases on the command line, in a scan and in
  the source tree's ``validation/``.
* :func:`generator` (base, k): a numpy Generator for the numbers Python draws itself (a
  configuration's radius spread, the order of species on a lattice).
* :func:`successor` (seed): the velocity seed of set-ups that pair it with a position seed
  (the ``demo`` command, :func:`pyedmd.experiments.gravity_column`).

Every module takes its seeds from here, so that these rules are written once.
"""

from __future__ import annotations

import operator

import numpy as np

__all__ = ["SEED_LIMIT", "SEED_RULE", "in_range", "normalise", "derive_seed", "derive_seeds",
           "generator", "successor"]

#: Seeds are below this: the C library's generators take a ``uint64_t``.
SEED_LIMIT = 2**64
#: What a seed must be, in the words of every error message about one.
SEED_RULE = "an integer in [0, 2**64)"


def in_range(seed) -> bool:
    """Whether the integer ``seed`` is in [0, 2**64)."""
    return 0 <= seed < SEED_LIMIT


def normalise(seed) -> int:
    """``seed`` as a Python int in [0, 2**64) (anything with ``__index__``), or a fresh seed
    from the operating system's entropy (``numpy.random.SeedSequence().entropy`` truncated to
    64 bits) for None; a ValueError naming the value otherwise."""
    if seed is None:
        return int(np.random.SeedSequence().entropy) & (SEED_LIMIT - 1)
    try:
        s = operator.index(seed)
    except TypeError:
        raise ValueError(f"seed must be {SEED_RULE}, got {seed!r}") from None
    if not in_range(s):
        raise ValueError(f"seed must be {SEED_RULE}, got {seed!r}")
    return s


def derive_seed(base_seed, index) -> int:
    """A 63-bit seed for run ``index`` from ``base_seed`` (numpy SeedSequence: independent
    streams for different indices, the same number on every machine).

    The index is the sequence's spawn key, not more entropy: an entropy list is read as one
    long number with trailing zero words dropped, so ``[b, k]`` made ``(2**32 * 5 + 3, 0)`` and
    ``(3, 5)``, or ``(7, 0)`` and ``[7]``, the same seed; the spawn key is kept apart."""
    ss = np.random.SeedSequence(int(base_seed), spawn_key=(int(index),))
    return int(ss.generate_state(1, dtype=np.uint64)[0]) & (2**63 - 1)


def derive_seeds(base_seed, count) -> list:
    """``[derive_seed(base_seed, k) for k in range(count)]``."""
    return [derive_seed(base_seed, k) for k in range(int(count))]


def generator(base_seed, index) -> np.random.Generator:
    """A numpy Generator for stream ``index`` of ``base_seed``, seeded with the entropy list
    ``[base_seed, index]``. (Not :func:`derive_seed`'s spawn key: a configuration's radii
    and lattice orders have always been drawn so, and a configuration file keeps building
    the same gas.)"""
    return np.random.default_rng(np.random.SeedSequence([int(base_seed), int(index)]))


def successor(seed) -> int:
    """The seed after ``seed`` (both in [0, 2**64)): ``seed + 1``, and 0 after the largest,
    which would otherwise leave the range."""
    return (normalise(seed) + 1) % SEED_LIMIT
