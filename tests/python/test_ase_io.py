"""ASE: to_atoms fields, and the extxyz round trip through ase.io."""

import numpy as np
import pytest

ase = pytest.importorskip("ase")
import ase.io  # noqa: E402

import pyedmd  # noqa: E402
from pyedmd.io import TrajectoryWriter, read_trajectory  # noqa: E402
from edmd_helpers import make_gas  # noqa: E402


@pytest.fixture
def mixed_gas():
    rng = np.random.default_rng(3)
    n = 40
    radii = rng.uniform(0.01, 0.03, n)
    gas, _, _ = make_gas(n=n, radius=radii, box=(1.5, 1.0), periodic=(True, False), seed=6,
                         masses=rng.uniform(0.5, 2.0, n), species=np.arange(n) % 3,
                         restitution=0.9)
    gas.run(collisions=100)
    return gas


def test_to_atoms_fields(mixed_gas):
    gas = mixed_gas
    atoms = gas.to_atoms()
    n = gas.n
    assert isinstance(atoms, ase.Atoms) and len(atoms) == n
    p = atoms.get_positions()
    np.testing.assert_array_equal(p[:, :2], gas.positions)
    np.testing.assert_array_equal(p[:, 2], 0.0)
    np.testing.assert_array_equal(atoms.cell[:], [[1.5, 0, 0], [0, 1.0, 0], [0, 0, 1.5]])
    assert tuple(atoms.pbc) == (True, False, False)
    np.testing.assert_array_equal(atoms.get_masses(), gas.masses)
    v = atoms.get_velocities()
    np.testing.assert_allclose(v[:, :2], gas.velocities, rtol=1e-15, atol=1e-15)
    np.testing.assert_array_equal(v[:, 2], 0.0)
    np.testing.assert_array_equal(atoms.arrays["radius"], gas.radii)
    np.testing.assert_array_equal(atoms.arrays["id"], np.arange(n))
    np.testing.assert_array_equal(atoms.arrays["species"], gas.species)
    np.testing.assert_array_equal(atoms.get_tags(), gas.species)
    np.testing.assert_array_equal(atoms.arrays["collisions"], gas.collision_counts)
    np.testing.assert_array_equal(atoms.arrays["wall_collisions"], gas.wall_collision_counts)
    assert atoms.arrays["collisions"].sum() == 2 * gas.n_collisions == 200
    assert atoms.info["time"] == gas.time
    assert atoms.info["n_collisions"] == gas.n_collisions
    assert atoms.get_kinetic_energy() == pytest.approx(gas.kinetic_energy, rel=1e-13)
    # a copy: changing the atoms does not change the gas
    atoms.positions[:] = 0.0
    assert gas.positions.max() > 0


def _read_frames(path):
    return list(read_trajectory(path))


def test_extxyz_round_trip_preserves_state(mixed_gas, tmp_path):
    path = tmp_path / "traj.xyz"
    recorded = []

    def remember(g):
        recorded.append((g.time, g.positions, g.velocities))

    with TrajectoryWriter(path) as traj:
        traj(mixed_gas)
        remember(mixed_gas)

        def both(g):
            traj(g)
            remember(g)

        mixed_gas.run(until=mixed_gas.time + 0.5, sample_every=0.1, on_sample=both)
        assert traj.n_frames == len(recorded) >= 5
    assert traj.closed

    frames = _read_frames(path)
    # the writer's final frame: the state at the end time, which is not a sample time
    assert len(frames) == len(recorded) + 1 and frames[-1].info["time"] == mixed_gas.time
    recorded.append((mixed_gas.time, mixed_gas.positions, mixed_gas.velocities))
    for atoms, (t, pos, vel) in zip(frames, recorded):
        assert atoms.info["time"] == t  # bitwise: repr round-trips
        np.testing.assert_array_equal(atoms.get_positions()[:, :2], pos)
        np.testing.assert_array_equal(atoms.arrays["velo"][:, :2], vel)
        np.testing.assert_allclose(atoms.get_velocities()[:, :2], vel, rtol=1e-15, atol=1e-16)
        np.testing.assert_array_equal(atoms.arrays["radius"], mixed_gas.radii)
        np.testing.assert_array_equal(atoms.get_masses(), mixed_gas.masses)
        np.testing.assert_array_equal(atoms.arrays["species"], mixed_gas.species)
        np.testing.assert_array_equal(atoms.arrays["id"], np.arange(mixed_gas.n))
        assert tuple(atoms.pbc) == (True, False, False)
        np.testing.assert_array_equal(atoms.cell.lengths(), [1.5, 1.0, 1.5])
    # per-disc collision counts of the last frame
    np.testing.assert_array_equal(frames[-1].arrays["collisions"], mixed_gas.collision_counts)

    # plain ASE reads it too (ase.io.read / iread with the extxyz format)
    plain = ase.io.read(path, index=":", format="extxyz")
    assert len(plain) == len(frames)
    np.testing.assert_array_equal(plain[-1].get_positions(), frames[-1].get_positions())
    assert plain[-1].get_tags().tolist() == mixed_gas.species.tolist()


def test_column_names_for_ovito(mixed_gas, tmp_path):
    path = tmp_path / "one.xyz"
    with TrajectoryWriter(path) as traj:
        traj.write(mixed_gas)
    lines = path.read_text().splitlines()
    assert lines[0] == str(mixed_gas.n)
    header = lines[1]
    props = header.split("Properties=")[1].split()[0].split(":")
    names = props[0::3]
    assert names[:2] == ["species", "pos"]
    for name in ("velo", "radius", "id", "masses", "momenta", "tags", "collisions"):
        assert name in names
    assert dict(zip(names, props[2::3]))["velo"] == "3"
    assert 'Lattice="1.5 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.5"' in header
    assert 'pbc="T F F"' in header
    assert len(lines) == mixed_gas.n + 2


def test_tiny_units_survive(tmp_path):
    """Lengths in metres (1e-7): a fixed-decimal format would lose them; repr does not."""
    L = 1e-6
    gas, pos, vel = make_gas(n=20, radius=2e-8, box=(L, L), seed=2, speed=1e-3)
    path = tmp_path / "tiny.xyz"
    with TrajectoryWriter(path) as traj:
        traj(gas)
    (atoms,) = _read_frames(path)
    np.testing.assert_array_equal(atoms.get_positions()[:, :2], gas.positions)
    np.testing.assert_array_equal(atoms.arrays["radius"], gas.radii)
    np.testing.assert_array_equal(atoms.arrays["velo"][:, :2], gas.velocities)


@pytest.mark.parametrize("suffix", [".xyz", ".gsd"])
def test_append_mode_and_closed_writer(walled_gas, tmp_path, suffix):
    if suffix == ".gsd":
        pytest.importorskip("gsd")
    path = tmp_path / f"a{suffix}"
    with TrajectoryWriter(path) as traj:
        traj(walled_gas)
    walled_gas.run(until=0.2)
    with TrajectoryWriter(path, mode="a") as traj:
        traj(walled_gas)
    times = [a.info["time"] for a in _read_frames(path)]
    assert times == [0.0, 0.2]
    with pytest.raises(ValueError):
        traj.write(walled_gas)
    traj.close()  # idempotent
    with TrajectoryWriter(path, mode="w") as traj:
        traj(walled_gas)
    assert len(_read_frames(path)) == 1
    with pytest.raises(ValueError):
        TrajectoryWriter(path, mode="r")


def test_writer_on_an_open_file(walled_gas, tmp_path):
    path = tmp_path / "f.xyz"
    with open(path, "w") as f:
        w = TrajectoryWriter(f)
        w(walled_gas)
        w.close()
        assert not f.closed  # not ours to close
        f.write("")
    assert len(_read_frames(path)) == 1


def test_read_trajectory_index(walled_gas, tmp_path):
    path = tmp_path / "i.xyz"
    with TrajectoryWriter(path) as traj:
        walled_gas.run(until=0.5, sample_every=0.1, on_sample=traj)
    last = list(read_trajectory(path, index=-1))
    assert len(last) == 1 and last[0].info["time"] == 0.5
