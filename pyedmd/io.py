"""Trajectories as extended XYZ (extxyz) files that ASE and OVITO read.

Each frame is one gas state::

    N
    Lattice="Lx 0 0 0 Ly 0 0 0 c" Properties=species:S:1:pos:R:3:velo:R:3:momenta:R:3:
        masses:R:1:radius:R:1:id:I:1:tags:I:1:collisions:I:1:wall_collisions:I:1
        time=... n_collisions=... n_wall_collisions=... kinetic_energy=...
        dissipated_energy=... pbc="T T F"
    X x y 0 vx vy 0 px py 0 m r id species collisions wall_collisions
    ...

(the comment line is one line). Columns and why:

* ``species`` (ASE's name for the chemical-symbol column) is ``X`` for every disc: a valid
  symbol, so ``ase.io.read`` accepts it; OVITO shows one particle type.
* ``pos`` (z = 0), cell c = max(Lx, Ly) and ``pbc`` per axis, z never periodic.
* ``velo``: the velocities, 3 components (z = 0). OVITO maps a ``velo`` column to its
  Velocity property. ASE has no velocity column: it stores momenta, so ``momenta`` (m v) is
  written as well, which makes ``atoms.get_velocities()`` work after ``ase.io.read``; the
  exact velocities are in ``atoms.arrays['velo']``.
* ``masses``: ASE's name; ``atoms.get_masses()`` works after reading.
* ``radius`` (OVITO: Radius, the display size) and ``id`` (the disc index; OVITO: Particle
  Identifier).
* ``tags``: the species tag. It cannot be written under the name ``species``, which extxyz
  reserves for the symbols (ASE's writer even drops an array of that name); ASE reads it back
  as ``atoms.get_tags()``, and :func:`read_trajectory` also restores ``arrays['species']``.
* ``collisions``, ``wall_collisions``: the per-disc counts.

Numbers are written with Python's shortest round-trip representation (``repr``), so the
values read back are bitwise the values written. This is why frames are formatted here rather
than by ``ase.io.write(..., format='extxyz')``: ASE's writer uses a fixed ``%16.8f``, which
keeps only 8 decimals (useless for lengths of 1e-7 in SI units, and not a round trip) and
drops an array named ``species``. Formatting costs about 6 microseconds per disc per frame.
ASE is needed only to read (:func:`read_trajectory`), not to write.
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["TrajectoryWriter", "read_trajectory", "format_frame", "PROPERTIES"]

#: The ``Properties`` of every frame this module writes (what identifies an edmd trajectory).
PROPERTIES = (
    "species:S:1:pos:R:3:velo:R:3:momenta:R:3:masses:R:1:radius:R:1:"
    "id:I:1:tags:I:1:collisions:I:1:wall_collisions:I:1"
)
_ROW = "X %r %r 0 %r %r 0 %r %r 0 %r %r %d %d %d %d\n"


def _tf(flag):
    return "T" if flag else "F"


def format_frame(gas) -> str:
    """One extxyz frame (with its trailing newline) for the current state of ``gas``."""
    n = len(gas)
    lx, ly = gas.box
    px, py = gas.periodic
    c = max(lx, ly)
    st = gas.stats()
    pos = gas.positions
    vel = gas.velocities
    masses = gas.masses
    mom = vel * masses[:, None]
    cols = np.empty((n, 12), dtype=object)
    cols[:, 0:2] = pos
    cols[:, 2:4] = vel
    cols[:, 4:6] = mom
    cols[:, 6] = masses
    cols[:, 7] = gas.radii
    cols[:, 8] = np.arange(n, dtype=np.int64)
    cols[:, 9] = gas.species.astype(np.int64)
    cols[:, 10] = gas.collision_counts.astype(np.int64)
    cols[:, 11] = gas.wall_collision_counts.astype(np.int64)
    head = (
        f"{n}\n"
        f'Lattice="{lx!r} 0.0 0.0 0.0 {ly!r} 0.0 0.0 0.0 {c!r}" '
        f"Properties={PROPERTIES} "
        f"time={st.time!r} n_collisions={st.n_collisions} "
        f"n_wall_collisions={st.n_wall_collisions} "
        f"kinetic_energy={st.kinetic_energy!r} dissipated_energy={st.dissipated_energy!r} "
        f'pbc="{_tf(px)} {_tf(py)} F"\n'
    )
    # One formatting operation for all rows (no Python loop over the discs).
    body = (_ROW * n) % tuple(cols.ravel().tolist())
    return head + body


class TrajectoryWriter:
    """Appends extxyz frames to one open file.

    ``TrajectoryWriter(path, mode='w', gas=None, endpoints=True)``: ``mode`` ``'w'`` starts
    a new file, ``'a'`` appends to an existing one. ``path`` may also be an open text file
    (it is then not closed by :meth:`close`). A context manager, and callable:
    ``writer(gas)`` is ``writer.write(gas)``, so it can be passed as ``on_sample``.

    ``endpoints`` (on by default) makes the file hold the run's first and last states, as
    ``edmd run`` writes them: with ``gas`` given, its current state is written at once (the
    initial frame; not when appending, whose file already ends with it), and a normal
    :meth:`close` (the end of a ``with`` block without an exception) writes the current
    state of the last gas seen as the final frame unless that very state is already the
    last frame. ``endpoints=False`` writes only the frames asked for::

        with pyedmd.io.TrajectoryWriter("run.xyz", gas=gas) as traj:   # t = 0 written
            gas.run(until=10.0, sample_every=0.3, on_sample=traj)
        # frames at 0, 0.3, ..., 9.9 and the final state at 10.0
    """

    def __init__(self, path, mode="w", *, gas=None, endpoints=True):
        if mode not in ("w", "a"):
            raise ValueError(f"mode must be 'w' or 'a', got {mode!r}")
        if hasattr(path, "write"):
            self._file = path
            self._owned = False
            self.path = getattr(path, "name", None)
        else:
            self.path = os.fspath(path)
            self._file = open(self.path, mode, encoding="ascii", newline="\n")
            self._owned = True
        #: Frames written by this writer.
        self.n_frames = 0
        self.endpoints = bool(endpoints)
        self._gas = gas
        self._last = None  # (gas, time, n_events) of the last frame written
        if gas is not None and self.endpoints and mode == "w":
            self.write(gas)

    def write(self, gas) -> None:
        """Append one frame: the current state of ``gas``."""
        if self._file is None:
            raise ValueError("write to a closed TrajectoryWriter")
        self._file.write(format_frame(gas))
        self.n_frames += 1
        self._gas = gas
        self._last = (id(gas), gas.time, gas.n_events)

    __call__ = write

    def flush(self) -> None:
        if self._file is not None:
            self._file.flush()

    def close(self, final=True) -> None:
        """Close the file (if this writer opened it), first writing the final frame (see
        ``endpoints``; ``final=False`` skips it). Idempotent."""
        if self._file is not None:
            g = self._gas
            if final and self.endpoints and g is not None and \
                    self._last != (id(g), g.time, g.n_events):
                self.write(g)
            if self._owned:
                self._file.close()
            else:
                self._file.flush()
            self._file = None

    @property
    def closed(self) -> bool:
        return self._file is None

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        # after an exception (Ctrl-C included) the gas is not at a planned end
        self.close(final=exc_type is None)
        return False

    def __del__(self):
        try:
            self.close(final=False)
        except Exception:
            pass


def read_trajectory(path, index=":"):
    """Iterate over the frames of an extxyz file as ``ase.Atoms`` (through ``ase.io.iread``).

    Besides what ASE restores (positions, cell, pbc, masses, momenta, tags, ``info``
    including ``time``, and the arrays ``velo``, ``radius``, ``id``, ``collisions``,
    ``wall_collisions``), each frame gets ``arrays['species']`` from the tags, as in
    :meth:`pyedmd.Gas.to_atoms`. ``index`` selects frames as in ``ase.io.iread``.
    Use ``list(read_trajectory(path))`` for all frames at once.
    """
    from ase.io import iread

    for atoms in iread(os.fspath(path), index=index, format="extxyz"):
        if "species" not in atoms.arrays and "tags" in atoms.arrays:
            atoms.new_array("species", atoms.arrays["tags"].astype(np.int64))
        yield atoms
