"""Dense states: Lubachevsky-Stillinger compression (validation experiment 10)."""

from __future__ import annotations

import math
import os

import numpy as np

from ..errors import BoxError, FileError, GridError, InvalidArgumentError
from ..thermo import measure as _measure
from ..seeds import derive_seeds


def growth_gas(n=1000, fraction=0.3, seed=1, ratio=1.0, kT=1.0):
    """A periodic square box of ``n`` discs of mass 1 at packing fraction ``fraction``: radius
    1 (monodisperse, ``ratio`` 1) or a 50:50 mixture of radii 1 and ``ratio``, at random
    positions, Maxwell-Boltzmann velocities at ``kT`` (lengths in small radii)."""
    import pyedmd

    s_pos, s_vel = derive_seeds(seed, 2)
    radii = np.where(np.arange(n) % 2 == 1, float(ratio), 1.0)
    side = math.sqrt(math.pi * float(np.sum(radii ** 2)) / fraction)
    pos = pyedmd.random_positions(n, radii if ratio != 1.0 else 1.0, box=(side, side),
                                  seed=s_pos, periodic=True)
    vel = pyedmd.maxwell_velocities(n, kT, seed=s_vel)
    return pyedmd.Gas(pos, vel, radii, box=(side, side), periodic=True)


def _z_window(gas, target):
    """Run to packing fraction ``target``; Z = 1 + dW / (2 dt N kT) over the stretch
    (:func:`pyedmd.thermo.measure`)."""
    a = gas.stats()
    gas.run(packing_fraction=target)
    b = gas.stats()
    if not b.time > a.time:  # (an empty window: nothing to measure)
        return math.nan
    return _measure(gas, a, b).z


def compression_eos(n=1000, start=0.30, end=0.65, rate=1e-4, points=8, window=0.01, blocks=4,
                    seed=1, kT=1.0, rescale_every=1.0):
    """Slow compression of an elastic monodisperse gas from packing fraction ``start`` to
    ``end`` at relative rate ``rate`` (per time, lengths in radii, kT and mass 1), rescaled
    to kT every ``rescale_every`` collisions per disc: the compressibility factor Z from the
    collision virial over ``blocks`` sub-windows spanning ``window`` in packing fraction
    centred on each of ``points`` fractions up to ``end``. Returns {'phi': [...],
    'z_blocks': [[...], ...], 'phi_blocks': the sub-windows' middles, 'collisions': total}."""
    gas = growth_gas(n, start, seed, 1.0, kT)
    gas.run(mean_collisions=2.0)  # random placement: a few collisions to lose its memory
    gas.growth_rate = rate
    gas.set_rescale(kT, rescale_every)
    centres = np.linspace(start, end - window / 2, points + 1)[1:]
    zs, phis = [], []
    for c in centres:
        gas.run(packing_fraction=c - window / 2)
        edges = np.linspace(c - window / 2, c + window / 2, blocks + 1)
        zs.append([_z_window(gas, e) for e in edges[1:]])
        phis.append((0.5 * (edges[1:] + edges[:-1])).tolist())
    return {"phi": centres.tolist(), "z_blocks": zs, "phi_blocks": phis,
            "collisions": gas.n_collisions, "rate": rate, "n": n,
            "max_overlap": gas.max_overlap}


def compress_to_jamming(n=1000, rate=1e-2, seed=1, ratio=1.4, start=0.5, pressure=1000.0,
                        fraction=None, kT=1.0, rescale_every=1.0):
    """Compress a gas (:func:`growth_gas`, ``ratio`` 1.4: the 50:50 mixture of O'Hern et al.,
    PRE 68, 011306 (2003)) from ``start`` at relative rate ``rate`` until its reduced
    pressure beta P A / N reaches ``pressure`` (or the packing fraction ``fraction``),
    rescaled to kT, the jam checked at fixed radii (:meth:`pyedmd.Gas.compress`). Returns
    the packing fraction reached, the global bond order |psi6|
    (:func:`pyedmd.analysis.psi6`), the stop reason, the largest overlap, the dimensionless
    rate of the first growth (``reduced_rate``), whether the jam held at fixed radii
    (``jammed_verified``), the reduced pressure it held (``held_pressure``) and the growths
    it took (``attempts``)."""
    from .. import analysis

    gas = growth_gas(n, start, seed, ratio, kT)
    reduced = gas.reduced_growth_rate(rate, kT)
    res = gas.compress(fraction=fraction, rate=rate, kT=kT, reduced_pressure=pressure,
                       rescale_every=rescale_every)
    return {"phi": gas.packing_fraction, "psi6": float(analysis.psi6(gas)[1]),
            "reason": res.reason, "max_overlap": gas.max_overlap, "n": n, "rate": rate,
            "reduced_rate": reduced, "jammed_verified": res.jammed_verified,
            "held_pressure": res.held_pressure, "attempts": res.attempts}


def compress(save, n=1000, fraction=None, pressure=None, rate=1e-2, ratio=1.0, start=0.3,
             seed=1, kT=1.0, hold=200.0, verify=True, result=False, trajectory=None,
             every=None):
    """Make a dense (``fraction``) or jammed (``pressure``: reduced pressure, the jam
    checked at fixed radii for ``hold`` collisions per disc unless ``verify`` is False:
    :meth:`pyedmd.Gas.compress`) configuration from :func:`growth_gas` and save it as a
    snapshot at ``save``; with ``trajectory``, also write the compression there
    (:class:`pyedmd.io.TrajectoryWriter`: its first and last states and, with ``every``, a
    frame every so much time of the growth). An existing file is never replaced
    (FileExistsError). Returns the gas, with ``result`` the pair (gas,
    :class:`pyedmd.CompressResult`)."""
    from ..io import TrajectoryWriter

    save = os.fspath(save)
    # refused before the compression, which may take long, rather than when saving after it
    if not save:
        raise InvalidArgumentError("compress: the snapshot path (--save) is empty; give a "
                                   "file name")
    for path in (save, trajectory):
        if path is None:
            continue
        if os.path.exists(path):
            raise FileExistsError(f"{path} exists; choose another name")
        folder = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(folder):
            raise FileError(f"{path}: there is no folder {folder} to write it in")
    kwargs = dict(fraction=fraction, rate=rate, kT=kT, reduced_pressure=pressure,
                  verify=verify, hold=hold)
    try:
        gas = growth_gas(n, start, seed, ratio, kT)
        if trajectory is None:
            res = gas.compress(**kwargs)
        else:
            with TrajectoryWriter(trajectory, mode="x", gas=gas) as traj:
                res = gas.compress(**kwargs, sample_every=every,
                                   on_sample=traj if every else None)
    except (BoxError, GridError) as exc:
        # the box's side grows as the square root of the count: with few discs it is too
        # small for them (at the start, or once they have grown), whatever the message says
        raise type(exc)(f"compress: {n} disc{'s are' if n != 1 else ' is'} too few for a "
                        f"periodic box sized for packing fraction {start:g} ({exc.message}); "
                        "use more discs (--n)", exc.code) from None
    with open(save, "xb") as f:  # (exclusive: a file made meanwhile is not overwritten)
        f.write(gas.to_bytes())
    return (gas, res) if result else gas
