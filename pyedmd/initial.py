"""Initial conditions, computed by libedmd (GSL's MT19937 generator).

Every random function takes ``seed``: the same seed gives the same numbers, on every run and
machine (the C library draws them). ``seed=None`` draws a fresh seed from the operating
system's entropy (``numpy.random.SeedSequence().entropy`` truncated to 64 bits), so results
then differ from call to call; pass a seed (an integer in [0, 2**64)) to make a set-up
reproducible.

Regions are ``(x0, x1, y0, y1)``: *edges*, while :class:`pyedmd.Gas` takes the box as side
lengths ``box=(Lx, Ly)``. Every function with a region therefore also takes ``box=(Lx, Ly)``
(the same tuple as the gas, or the gas itself), meaning the whole box [0, Lx] x [0, Ly]:
``random_positions(n, r, box=box)`` then ``Gas(pos, vel, r, box=box)`` cannot disagree.
Giving both ``region`` and ``box`` is an error, and a region of two numbers (side lengths
given as edges) is refused with a pointer to ``box=``. All arrays returned are new float64
numpy arrays.
"""

from __future__ import annotations

import operator

import numpy as np

from ._ffi import ffi, lib, new_msg, MSG_SIZE
from .errors import OutOfMemoryError, check
from ._convert import per_disc, periodic_mask, to_double
from .seeds import normalise as _seed

__all__ = [
    "MAX_DISCS",
    "CLOSE_PACKING",
    "random_positions",
    "lattice_positions",
    "packing_radius",
    "coverage_radius",
    "isotropic_velocities",
    "maxwell_velocities",
    "walls_mask",
]


#: The largest number of discs the engine takes (``MAX_DISCS`` of libedmd's sim.c): checked
#: before any array of that size is allocated.
MAX_DISCS = 2**31 - 2

#: Densest packing of equal discs, pi / (2 sqrt 3) (the triangular lattice; Thue).
CLOSE_PACKING = 3.141592653589793 / (2.0 * 3.0 ** 0.5)

_UNIT_SQUARE = (0.0, 1.0, 0.0, 1.0)


def _n(n, allocates=True) -> int:
    """``n`` checked; for a function that allocates n discs' arrays also against the engine's
    limit (an :class:`~pyedmd.errors.OutOfMemoryError`, as the library's own N check)."""
    try:
        k = operator.index(n)
    except TypeError:
        raise ValueError(f"n must be a non-negative integer, got {n!r}") from None
    if k < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    if allocates and k > MAX_DISCS:
        raise OutOfMemoryError(f"n = {k} is beyond the engine's limit of {MAX_DISCS} discs",
                               lib.EDMD_ENOMEM)
    return k


def _region(region, box=None):
    """The C region (edges) from ``region`` or ``box`` (side lengths, or a gas)."""
    if box is not None:
        if region is not None:
            raise ValueError("give region (edges x0, x1, y0, y1) or box (side lengths Lx, Ly), "
                             "not both")
        sides = getattr(box, "box", box)
        try:
            lx, ly = (to_double(v) for v in sides)
        except (TypeError, ValueError):
            raise ValueError(f"box must be (Lx, Ly) or a Gas, got {box!r}") from None
        region = (0.0, lx, 0.0, ly)
    elif region is None:
        region = _UNIT_SQUARE
    try:
        try:
            arr = np.asarray(region, dtype=np.float64)
        except OverflowError:  # an int beyond doubles: its infinity, refused as such
            arr = np.asarray([to_double(v) for v in region], dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"region must be (x0, x1, y0, y1), got {region!r}") from None
    if arr.shape == (2,):
        raise ValueError(f"region takes four edges (x0, x1, y0, y1), got {region!r}; for a box "
                         "of side lengths (Lx, Ly), as pyedmd.Gas takes it, pass box=(Lx, Ly)")
    if arr.shape != (4,):
        raise ValueError(f"region must be (x0, x1, y0, y1), got shape {arr.shape}")
    return ffi.new("double[4]", [float(v) for v in arr])


def _periodic(periodic, box):
    """``periodic`` as given, else (with ``box`` a gas) the gas's periodic axes."""
    if periodic is None:
        return tuple(getattr(box, "periodic", (False, False)))
    return periodic


def _out(n, width):
    shape = (n, width) if width else (n,)
    arr = np.zeros(shape, dtype=np.float64)
    # A valid pointer even for n = 0 (the library reports n = 0 itself).
    buf = ffi.from_buffer("double[]", arr if arr.size else np.zeros(2), require_writable=True)
    return arr, buf


def walls_mask(walls) -> int:
    """EDMD_WALL_* mask from (left, right, bottom, top) bools, or an int mask as is."""
    if isinstance(walls, (int, np.integer)) and not isinstance(walls, (bool, np.bool_)):
        mask = int(walls)
        if not 0 <= mask <= 15:
            raise ValueError(f"walls mask must be in [0, 15], got {walls!r}")
        return mask
    flags = tuple(walls)
    if len(flags) != 4:
        raise ValueError(f"walls must be (left, right, bottom, top) bools or a mask, got {walls!r}")
    bits = (lib.EDMD_WALL_LEFT, lib.EDMD_WALL_RIGHT, lib.EDMD_WALL_BOTTOM, lib.EDMD_WALL_TOP)
    return sum(b for b, f in zip(bits, flags) if f)


def _scalar_or_per_disc(name, value, n):
    """A C argument pair (pointer to n doubles or NULL, scalar used when NULL) for a value
    that is a scalar or has shape (n,); also the array the pointer refers to, which the
    caller keeps alive for the call."""
    scalar, keep = per_disc(name, value, n)
    if keep is None:
        return ffi.NULL, scalar, None
    return (ffi.from_buffer("double[]", keep) if n else ffi.NULL), 0.0, keep


def random_positions(n, radius, region=None, seed=None, periodic=None, *, box=None):
    """Random non-overlapping centres of ``n`` discs, shape (n, 2) (length).

    ``radius`` is a scalar or one radius per disc (shape (n,)). ``region`` (edges; default
    the unit square) or ``box`` (side lengths (Lx, Ly), or a gas: its box and periodic
    axes) is where the discs go. Each disc lies wholly inside the region on its
    non-periodic axes; on a periodic axis (``periodic``: a bool or a pair
    (x, y)) the centres fill [x0, x1) and overlaps are checked across the wrap. Larger discs
    are placed first. Raises :class:`~pyedmd.errors.PackingError` when the discs cannot be
    placed (random placement jams near a packing fraction of 0.547; use
    :func:`lattice_positions` for denser states). Reproducible with ``seed``.
    """
    n = _n(n)
    radii_ptr, scalar, keep = _scalar_or_per_disc("radius", radius, n)
    out, buf = _out(n, 2)
    msg = new_msg()
    code = lib.edmd_place_random(
        n, radii_ptr, scalar, _region(region, box), periodic_mask(_periodic(periodic, box)),
        _seed(seed), buf, msg,
        MSG_SIZE,
    )
    del keep
    check(code, msg)
    return out


def lattice_positions(n, radius, region=None, periodic=None, *, box=None):
    """Centres of ``n`` discs of radius ``radius`` on a triangular lattice in ``region``
    (edges; default the unit square) or ``box`` (side lengths, or a gas), shape (n, 2)
    (length).

    Rows and columns are chosen so the nearest-neighbour distance is as large as possible (up
    to close packing, 0.9069); on periodic axes the spacing divides the side so the lattice
    tiles across the wrap. Raises :class:`~pyedmd.errors.PackingError` when ``n`` discs of
    that radius do not fit. Deterministic (no seed).
    """
    n = _n(n)
    out, buf = _out(n, 2)
    msg = new_msg()
    code = lib.edmd_place_lattice(
        n, to_double(radius), _region(region, box), periodic_mask(_periodic(periodic, box)), buf,
        msg, MSG_SIZE
    )
    check(code, msg)
    return out


def packing_radius(n, fraction, region=None, walls=None, *, box=None):
    """The radius (length) by the report's *wall-margin* formula: ``n`` discs of it cover
    ``fraction`` of the region shrunk by r at each side in ``walls`` (the area open to the
    centres).

    ``walls`` is (left, right, bottom, top) bools or an ``EDMD_WALL_*`` mask (default: all
    four; with ``box`` a gas, its walls). Solves n pi r^2 = fraction (W - r kx)(H - r ky),
    kx, ky the number of walled sides per axis; with region (0, 1, 0, 0.5), walls left,
    right and bottom and fraction 1/2 this is the report's eq. (3), r = (sqrt(N pi) - 1) /
    (2 (N pi - 1)). The discs' true coverage n pi r^2 / (W H) is then *below* ``fraction``
    (0.3 with four walls and n = 1000 gives 0.2886); with ``walls`` all False it is
    ``fraction`` itself (see :func:`coverage_radius`). ``region`` (edges) or ``box`` (side
    lengths, or a gas) as in :func:`random_positions`. Returns a float.
    """
    n = _n(n, allocates=False)
    if walls is None:
        per = getattr(box, "periodic", (False, False))
        walls = (not per[0], not per[0], not per[1], not per[1])
    r = ffi.new("double *")
    msg = new_msg()
    code = lib.edmd_packing_radius(
        n, to_double(fraction), _region(region, box), walls_mask(walls), r, msg, MSG_SIZE
    )
    check(code, msg)
    return float(r[0])


def coverage_radius(n, coverage, region=None, *, box=None):
    """The radius (length) at which ``n`` equal discs cover the fraction ``coverage`` of
    ``region`` (edges) or ``box`` (side lengths, or a gas): n pi r^2 = coverage W H, the
    packing fraction as the literature (and ``packing_fraction`` in a configuration) means
    it. Returns a float."""
    return packing_radius(n, coverage, region, walls=(False,) * 4, box=box)


def isotropic_velocities(n, speed, seed=None):
    """Velocities of magnitude ``speed`` (length/time) in uniformly random directions,
    shape (n, 2). Reproducible with ``seed``."""
    n = _n(n)
    out, buf = _out(n, 2)
    msg = new_msg()
    code = lib.edmd_velocities_isotropic(n, to_double(speed), _seed(seed), buf, msg, MSG_SIZE)
    check(code, msg)
    return out


def maxwell_velocities(n, kT, masses=1.0, seed=None):
    """Maxwell-Boltzmann velocities at temperature ``kT`` (energy), shape (n, 2)
    (length/time): each component normal with variance kT / m_i, then the centre-of-mass
    velocity removed so the total momentum is zero (n >= 2). ``masses`` is a scalar or shape
    (n,). Reproducible with ``seed``."""
    n = _n(n)
    masses_ptr, scalar, keep = _scalar_or_per_disc("masses", masses, n)
    out, buf = _out(n, 2)
    msg = new_msg()
    code = lib.edmd_velocities_maxwell(
        n, to_double(kT), masses_ptr, scalar, _seed(seed), buf, msg, MSG_SIZE
    )
    del keep
    check(code, msg)
    return out
