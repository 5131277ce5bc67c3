"""Open trajectories in ASE's GUI (``ase.gui``) with every disc at its true radius.

``python -m pyedmd view FILE.extxyz`` (or :func:`view`) reads the frames with
:func:`pyedmd.io.read_trajectory` and opens them in ASE's GUI, looking down the z axis at
the box.

Why a mapping is needed
-----------------------
ASE's GUI draws every atom with the radius of its *element* (``Images.covalent_radii[Z]``
times the ``radii_scale`` setting, 0.89 by default) and ignores per-atom columns such as
``radius``. A file of discs of radius 0.003 written as plain atoms (symbol ``X``) therefore
shows huge overlapping spheres of radius 0.2 * 0.89. The viewer gives each *disc class* its
own element and gives that element the class's radius:

* a class is one species tag (``species`` / ``tags`` column) together with one radius; a
  species whose discs all have the same radius (the usual case: a monodisperse gas, the
  report's two-mass mixture, the crater's bed and projectile) is one class, and is drawn
  exactly;
* the classes are numbered 1, 2, 3, ... and drawn as elements H, He, Li, ... (atomic numbers
  1 to 109; only the numbers matter, chemistry does not). Those elements' entries of the
  GUI's radius table (``images.covalent_radii``, a copy: ``ase.data.covalent_radii`` itself
  is not changed) are set to the class radius, and ``radii_scale`` to 1;
* colours are per species, not per class (matplotlib's ``tab10`` cycle, the colours of
  :mod:`pyedmd.plot`), by overriding the GUI's colour of each element.

What is lost for continuous polydispersity
------------------------------------------
A species whose radii vary continuously (e.g. drawn from a distribution) has as many radii as
discs, while the GUI has at most 109 usable elements. Such a species is split into at most
``radius_classes`` classes (default 8, chosen so all species fit in 109) by quantiles of its
radii, and every disc of a class is drawn with the **mean radius of its class**; with
``radius_classes=1`` it is one class drawn at the **mean radius of the species**. A disc then
appears larger or smaller than it is by up to half the width of its class (overlaps or gaps
that are not real may show), although the file keeps the exact radius of every disc
(``atoms.arrays['radius']``, shown in the GUI's atom info). The true picture of a
polydisperse system is :func:`pyedmd.plot.plot_discs` (every disc at its own radius) or
OVITO, which maps the ``radius`` column to each particle's display radius.

The element symbols (H, He, ...) appear in the GUI's status line in place of the species;
the ``species``, ``id``, ``radius``, ``velo`` and ``collisions`` columns are kept in each
frame's arrays. Large systems: the GUI draws with Tk canvas items, which is fine for 10^4
discs and slow (seconds per redraw) for 10^5.

The window title shows the file, the frame number and the frame's simulated time
(:func:`frame_title`), which ASE's own title leaves out.

ASE's GUI needs tkinter and a display (an X server; ``Xvfb`` for headless use).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

__all__ = ["DiscClasses", "classify", "prepare_frames", "make_images", "make_gui", "view",
           "box_on_canvas", "frame_title", "MAX_ELEMENT"]

#: Largest atomic number used for a class (ASE's colour table covers Z = 1 .. 109).
MAX_ELEMENT = 109


@dataclass
class DiscClasses:
    """The mapping of discs to elements.

    Attributes
    ----------
    numbers : int array (N,)
        The atomic number each disc is drawn as.
    radius : dict {Z: float}
        Drawn radius of each element (length): the mean radius of its class.
    species : dict {Z: int}
        The species tag of each element.
    color : dict {Z: '#rrggbb'}
        Colour of each element (the colour of its species).
    exact : bool
        True when every disc is drawn at exactly its own radius.
    max_error : float
        Largest ``|drawn radius - true radius| / true radius`` over the discs (0 when exact).
    """

    numbers: np.ndarray
    radius: dict
    species: dict
    color: dict
    exact: bool
    max_error: float


def _hex(rgba):
    return "#{:02x}{:02x}{:02x}".format(*(int(round(255 * c)) for c in rgba[:3]))


def classify(radii, species, radius_classes=None, rtol=1e-9) -> DiscClasses:
    """Map discs to elements: one element per (species, radius) class.

    ``radii`` (length) and ``species`` have length N. A species whose radii agree to
    ``rtol`` is one class. Otherwise it is split by radius quantiles into at most
    ``radius_classes`` classes (default: as many as fit, at most 8 per polydisperse species,
    so that every class has an element among Z = 1 .. 109), each drawn at its mean radius.
    """
    from .plot import species_colors

    radii = np.asarray(radii, dtype=float)
    species = np.asarray(species, dtype=np.int64)
    n = len(radii)
    tags = sorted(int(s) for s in np.unique(species))
    if len(tags) > MAX_ELEMENT:
        raise ValueError(f"{len(tags)} species: ASE's GUI can show at most {MAX_ELEMENT}")
    poly = []
    for t in tags:
        r = radii[species == t]
        if r.max() - r.min() > rtol * r.max():
            poly.append(t)
    if radius_classes is None:
        room = MAX_ELEMENT - (len(tags) - len(poly))
        radius_classes = max(1, min(8, room // max(1, len(poly)))) if poly else 1
    radius_classes = int(radius_classes)
    if radius_classes < 1:
        raise ValueError(f"radius_classes must be >= 1, got {radius_classes}")
    numbers = np.zeros(n, dtype=np.int64)
    radius, spec, color = {}, {}, {}
    palette = species_colors(species)
    z = 0
    for t in tags:
        sel = np.flatnonzero(species == t)
        r = radii[sel]
        if t in poly and radius_classes > 1:
            edges = np.quantile(r, np.linspace(0.0, 1.0, radius_classes + 1))
            cls = np.clip(np.searchsorted(edges, r, side="right") - 1, 0, radius_classes - 1)
            groups = [sel[cls == k] for k in range(radius_classes) if np.any(cls == k)]
        else:
            groups = [sel]
        for g in groups:
            z += 1
            if z > MAX_ELEMENT:
                raise ValueError(f"more than {MAX_ELEMENT} disc classes: use fewer "
                                 "radius_classes")
            numbers[g] = z
            radius[z] = float(radii[g].mean())
            spec[z] = t
            color[z] = _hex(palette[t])
    drawn = np.array([radius[k] for k in numbers]) if n else np.zeros(0)
    err = float(np.max(np.abs(drawn - radii) / radii)) if n else 0.0
    return DiscClasses(numbers, radius, spec, color, err <= rtol, err)


def prepare_frames(frames, radius_classes=None):
    """Give the frames (``ase.Atoms`` from :func:`pyedmd.io.read_trajectory`) the atomic
    numbers of their disc classes (in place; the mapping is computed on the first frame and
    applied to all, which must have the same discs). Returns ``(frames, DiscClasses)``.

    Frames without a ``radius`` column keep ASE's element radii (nothing to map)."""
    frames = list(frames)
    if not frames:
        raise ValueError("no frames to show")
    first = frames[0]
    if "radius" not in first.arrays:
        return frames, None
    species = first.arrays.get("species", first.arrays.get("tags", np.zeros(len(first), int)))
    classes = classify(first.arrays["radius"], species, radius_classes)
    for k, atoms in enumerate(frames):
        if len(atoms) != len(first):
            raise ValueError(f"frame {k} has {len(atoms)} discs, the first has {len(first)}")
        atoms.numbers = classes.numbers
    return frames, classes


def make_images(frames, radius_classes=None):
    """An ``ase.gui.images.Images`` holding the frames, with each class's element radius set
    to the class radius and the radius scale 1. Returns ``(images, DiscClasses)``."""
    from ase.gui.images import Images

    frames, classes = prepare_frames(frames, radius_classes)
    images = Images()
    images.initialize(frames)
    if classes is not None:
        images.covalent_radii = np.array(images.covalent_radii, dtype=float, copy=True)
        for z, r in classes.radius.items():
            images.covalent_radii[z] = r
        images.atom_scale = 1.0
    return images, classes


def _read(path, index=":"):
    from .io import read_trajectory

    return list(read_trajectory(path, index=index))


def make_gui(path_or_frames, index=":", radius_classes=None, size=None):
    """ASE's GUI (an ``ase.gui.gui.GUI``, window open, main loop not started) showing the
    trajectory; returns ``(gui, DiscClasses)``. ``size`` = (width, height) of the drawing
    area in pixels (ASE's default 450 x 450). Call ``gui.run()`` to hand over to the user,
    or ``gui.window.win.update()`` to draw it (tests)."""
    from ase.gui.gui import GUI

    is_path = isinstance(path_or_frames, (str, os.PathLike))
    frames = _read(path_or_frames, index) if is_path else list(path_or_frames)
    times = [f.info.get("time") for f in frames]
    images, classes = make_images(frames, radius_classes)
    gui = GUI(images)
    name = os.path.basename(os.fspath(path_or_frames)) if is_path else "edmd"
    ase_set_frame = gui.set_frame

    def set_frame(frame=None, focus=False):
        # ASE's title names only the file: add the frame's simulated time
        ase_set_frame(frame, focus)
        gui.window.title = frame_title(name, gui.frame, len(times), times[gui.frame])

    gui.set_frame = set_frame
    if size is not None:
        w, h = (int(v) for v in size)
        gui.window.canvas.configure(width=w, height=h)
        gui.window.win.update_idletasks()
        gui.window.size[:] = [w, h]
    if classes is not None:
        for z, c in classes.color.items():
            gui.colors[z] = c
    # discs in the plane z = 0, seen from +z (ASE's default view), the box filling the window
    gui.set_frame(len(images) - 1, focus=True)
    gui.draw()
    return gui, classes


def frame_title(name, k, count, time):
    """The viewer's window title for frame ``k`` (from 0) of ``count``: the file name, the
    frame number and its simulated time (the frame's ``time``, in the file's time unit)."""
    t = "time unknown" if time is None else f"t = {float(time):.6g}"
    return f"{name} — frame {k + 1} of {count}, {t}"


def box_on_canvas(gui):
    """The box [0, Lx] x [0, Ly] in canvas pixels, as ``(left, top, right, bottom)``, using
    the GUI's current scale and centre (the transformation of ``ase.gui.view.View.draw``)."""
    atoms = gui.atoms
    cell = np.asarray(atoms.cell)
    axes = gui.scale * gui.axes * (1, -1, 1)
    offset = np.dot(gui.center, axes)
    offset[:2] -= 0.5 * np.asarray(gui.window.size)
    corners = np.array([[0, 0, 0], cell[0], cell[1], cell[0] + cell[1]], dtype=float)
    xy = (np.dot(corners, axes) - offset)[:, :2]
    return (float(xy[:, 0].min()), float(xy[:, 1].min()), float(xy[:, 0].max()),
            float(xy[:, 1].max()))


def view(path, index=":", radius_classes=None, size=None, quiet=False) -> int:
    """Open ``path`` (extxyz) in ASE's GUI and run it until the window is closed. ``index``
    selects frames as in ``ase.io.read`` (``':'`` all, ``'-1'`` the last). Prints how the
    discs were mapped to elements unless ``quiet``. Returns 0."""
    gui, classes = make_gui(path, index, radius_classes, size)
    if not quiet and classes is not None:
        parts = [f"species {classes.species[z]} -> Z={z} r={classes.radius[z]:.6g}"
                 for z in sorted(classes.radius)]
        head = "drawn exactly" if classes.exact else (
            f"polydisperse: radii drawn per class, up to {100 * classes.max_error:.2g}% off")
        print(f"view: {len(gui.images)} frame(s), {len(gui.atoms)} discs, {head}")
        for p in parts[:12]:
            print("  " + p)
        if len(parts) > 12:
            print(f"  ... {len(parts) - 12} more classes")
    gui.run()
    return 0
