"""pyedmd.viewer: ASE's GUI with every disc at its true radius.

The screenshot test opens a trajectory in ASE's GUI on a private X server (Xvfb), takes a
screenshot with xwd, reads it here (the XWD format, parsed with numpy: no ImageMagick
needed) and checks that the fraction of disc-coloured pixels inside the drawn box is within
10 % of the packing fraction. It needs the Debian packages xvfb, x11-apps (xwd) and a Python
with tkinter (python3-tk for Debian's Python); without them it is skipped with the reason.
"""

import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyedmd
from pyedmd import viewer


def _write(path, gas, frames=2, dt=0.05):
    with pyedmd.io.TrajectoryWriter(path) as w:
        w(gas)
        if frames > 1:
            gas.run(until=dt * (frames - 1), sample_every=dt, on_sample=w)
    return path


def _bidisperse(n=30, fraction=0.3, seed=1):
    """n discs, species 1 at 1.5 times the radius of species 0, covering `fraction`."""
    species = np.arange(n) % 2
    rel = np.where(species == 1, 1.5, 1.0)
    r0 = np.sqrt(fraction / (np.pi * np.sum(rel**2)))
    radii = r0 * rel
    pos = pyedmd.random_positions(n, radii, seed=seed)
    vel = pyedmd.isotropic_velocities(n, 1.0, seed=seed + 1)
    return pyedmd.Gas(pos, vel, radii, species=species)


# ---------------------------------------------------------------------------------------------
# the mapping (no display needed)


def test_one_element_per_species_with_the_species_radius():
    radii = np.array([0.01, 0.01, 0.02, 0.02, 0.01])
    species = np.array([0, 0, 1, 1, 0])
    c = viewer.classify(radii, species)
    assert c.exact and c.max_error == 0.0
    assert list(c.numbers) == [1, 1, 2, 2, 1]
    assert c.radius == {1: 0.01, 2: 0.02} and c.species == {1: 0, 2: 1}
    assert c.color[1] != c.color[2]


def test_one_species_with_two_radii_is_two_exact_classes():
    radii = np.array([0.01] * 5 + [0.05])
    c = viewer.classify(radii, np.zeros(6, int))
    assert c.exact and len(c.radius) == 2
    assert sorted(c.radius.values()) == [0.01, 0.05]
    assert c.color[1] == c.color[2]  # one species, one colour


def test_continuous_polydispersity_is_quantised_to_class_means():
    rng = np.random.default_rng(0)
    radii = rng.uniform(0.8, 1.2, 1000)
    c = viewer.classify(radii, np.zeros(1000, int), radius_classes=4)
    assert not c.exact and len(c.radius) == 4
    for z, r in c.radius.items():
        assert r == pytest.approx(radii[c.numbers == z].mean())
    assert 0.0 < c.max_error < 0.12  # at most about half a class width (0.1 / 1)
    one = viewer.classify(radii, np.zeros(1000, int), radius_classes=1)
    assert one.radius == {1: pytest.approx(radii.mean())}  # the species' mean radius
    auto = viewer.classify(radii, np.zeros(1000, int))
    assert len(auto.radius) == 8


def test_images_carry_the_radii_and_no_scale(tmp_path):
    gas = _bidisperse()
    path = _write(tmp_path / "t.extxyz", gas)
    frames = list(pyedmd.io.read_trajectory(path))
    images, classes = viewer.make_images(frames)
    assert images.atom_scale == 1.0
    for atoms in images:
        drawn = images.get_radii(atoms)
        assert np.allclose(drawn, atoms.arrays["radius"], rtol=1e-12)
    from ase.data import covalent_radii

    assert covalent_radii[1] == pytest.approx(0.31)  # ASE's own table is untouched


def test_view_command_without_a_file_fails_cleanly(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(Path(pyedmd.__file__).resolve().parents[1]))
    p = subprocess.run([sys.executable, "-m", "pyedmd", "view", str(tmp_path / "nope.xyz")],
                       capture_output=True, text=True, env=env, timeout=60)
    assert p.returncode == 1 and "nope.xyz" in p.stderr


# ---------------------------------------------------------------------------------------------
# the screenshot under Xvfb


def read_xwd(path):
    """An XWD screenshot (xwd -root) as an (height, width, 3) uint8 RGB array."""
    data = Path(path).read_bytes()
    h = struct.unpack(">25I", data[:100])
    header_size, version, pixmap_format, _depth, width, height = h[:6]
    byte_order, bits_per_pixel, bytes_per_line = h[7], h[11], h[12]
    masks = h[14:17]
    ncolors = h[19]
    if version != 7 or pixmap_format != 2 or bits_per_pixel not in (24, 32):
        pytest.skip(f"unexpected XWD layout (version {version}, format {pixmap_format}, "
                    f"{bits_per_pixel} bits per pixel)")
    offset = header_size + 12 * ncolors
    raw = np.frombuffer(data, np.uint8, count=height * bytes_per_line, offset=offset)
    raw = raw.reshape(height, bytes_per_line)
    if bits_per_pixel == 32:
        px = raw[:, :4 * width].copy().view("<u4" if byte_order == 0 else ">u4")
    else:
        b = raw[:, :3 * width].reshape(height, width, 3).astype(np.uint32)
        px = (b[..., 0] | b[..., 1] << 8 | b[..., 2] << 16) if byte_order == 0 else \
            (b[..., 2] | b[..., 1] << 8 | b[..., 0] << 16)
    px = px.reshape(height, width)
    chans = []
    for mask in masks:
        shift = (mask & -mask).bit_length() - 1
        chans.append(((px & mask) >> shift).astype(np.uint8))
    return np.stack(chans, axis=-1)


def _tkinter_problem():
    p = subprocess.run([sys.executable, "-c", "import tkinter, _tkinter"], capture_output=True,
                       text=True, timeout=60)
    if p.returncode != 0:
        return ("this Python has no tkinter (Debian: apt-get install python3-tk; a pyenv "
                "Python needs tk-dev when it is built): " + p.stderr.strip().splitlines()[-1])
    return None


@pytest.fixture
def xvfb():
    """A private X server (Xvfb) on a free display; yields the DISPLAY value."""
    for tool in ("Xvfb", "xwd"):
        if shutil.which(tool) is None:
            pytest.skip(f"{tool} not installed (Debian packages: xvfb, x11-apps)")
    problem = _tkinter_problem()
    if problem:
        pytest.skip(problem)
    r, w = os.pipe()
    proc = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1000x1000x24",
                             "-nolisten", "tcp"], pass_fds=(w,), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    os.close(w)
    try:
        with os.fdopen(r) as f:
            number = f.readline().strip()
        if not number:
            err = proc.stderr.read().decode(errors="replace") if proc.poll() is not None else ""
            pytest.skip(f"Xvfb did not start: {err.strip()[-300:]}")
        yield f":{number}"
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()


CHILD = r"""
import json, subprocess, sys, time
from pyedmd import viewer
gui, classes = viewer.make_gui(sys.argv[1], size=(800, 800))
win = gui.window.win
win.update()
gui.set_frame(len(gui.images) - 1, focus=True)
for _ in range(10):
    win.update()
    time.sleep(0.05)
canvas = gui.window.canvas
info = {"box": viewer.box_on_canvas(gui), "origin": [canvas.winfo_rootx(), canvas.winfo_rooty()],
        "size": [canvas.winfo_width(), canvas.winfo_height()], "colors": classes.color,
        "fg": gui.window.fg, "bg": gui.window.bg, "title": win.title()}
subprocess.run(["xwd", "-root", "-silent", "-out", sys.argv[2]], check=True)
print(json.dumps(info))
win.destroy()
"""


def _rgb(hex_colour):
    import matplotlib.colors

    return np.array([int(round(255 * c)) for c in matplotlib.colors.to_rgb(hex_colour)])


def test_gui_draws_discs_at_their_true_radius(tmp_path, xvfb):
    gas = _bidisperse(n=30, fraction=0.3)
    phi = np.pi * np.sum(gas.radii**2) / (gas.box[0] * gas.box[1])
    path = _write(tmp_path / "t.extxyz", gas, frames=2)
    shot = tmp_path / "shot.xwd"
    env = dict(os.environ, DISPLAY=xvfb,
               PYTHONPATH=str(Path(pyedmd.__file__).resolve().parents[1]))
    env.pop("MPLBACKEND", None)
    p = subprocess.run([sys.executable, "-c", CHILD, str(path), str(shot)], capture_output=True,
                       text=True, env=env, timeout=120)
    if p.returncode != 0 and ("couldn't connect to display" in p.stderr
                              or "no display" in p.stderr.lower()):
        pytest.skip(f"Tk cannot open the Xvfb display: {p.stderr.strip()[-300:]}")
    assert p.returncode == 0, p.stderr
    info = json.loads(p.stdout.strip().splitlines()[-1])
    assert info["title"] == "t.extxyz — frame 2 of 2, t = 0.05"  # the simulated time shown
    img = read_xwd(shot).astype(int)
    ox, oy = info["origin"]
    left, top, right, bottom = info["box"]
    # the box in screen pixels, inside its outline
    x0, x1 = int(np.ceil(ox + left)) + 2, int(np.floor(ox + right)) - 2
    y0, y1 = int(np.ceil(oy + top)) + 2, int(np.floor(oy + bottom)) - 2
    assert 300 < x1 - x0 < 800 and abs((x1 - x0) - (y1 - y0)) <= 2
    inside = img[y0:y1, x0:x1]
    disc_colours = [_rgb(c) for c in info["colors"].values()] + [_rgb(info["fg"])]
    is_disc = np.zeros(inside.shape[:2], bool)
    for c in disc_colours:
        is_disc |= np.abs(inside - c).sum(axis=-1) <= 30
    background = (np.abs(inside - _rgb(info["bg"])).sum(axis=-1) <= 30)
    assert (is_disc | background).mean() > 0.99  # nothing else is drawn inside the box
    fraction = is_disc.mean()
    assert fraction == pytest.approx(phi, rel=0.10), (fraction, phi)
    # and each species covers its own share (species 1 discs are 1.5 times larger)
    for z, colour in info["colors"].items():
        sp = viewer.classify(gas.radii, gas.species).species[int(z)]
        share = np.pi * np.sum(gas.radii[gas.species == sp] ** 2)
        own = (np.abs(inside - _rgb(colour)).sum(axis=-1) <= 30).mean()
        assert own == pytest.approx(share, rel=0.15), (sp, own, share)
