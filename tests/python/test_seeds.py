"""One room for seeds (pyedmd.seeds): every module checks a seed by the same rule, derives
child seeds by the same functions, and a seed the rule accepts is never turned into one it
refuses."""

import numpy as np
import pytest

import pyedmd
from pyedmd import cli, config, experiments, scan, seeds

LARGEST = seeds.SEED_LIMIT - 1


def test_the_derivations_live_in_seeds():
    # scan's public names are the same functions, not copies
    assert scan.derive_seed is seeds.derive_seed and scan.derive_seeds is seeds.derive_seeds
    s = seeds.derive_seeds(7, 3)
    assert s == [seeds.derive_seed(7, k) for k in range(3)] and len(set(s)) == 3
    assert all(0 <= x < 2**63 for x in s)


@pytest.mark.parametrize("seed", [0, 1, LARGEST, np.uint64(LARGEST), np.int8(3)])
def test_normalise_takes_every_integer_in_range(seed):
    s = seeds.normalise(seed)
    assert type(s) is int and s == int(seed)


def test_normalise_draws_a_fresh_seed_for_none():
    drawn = {seeds.normalise(None) for _ in range(4)}
    assert len(drawn) == 4 and all(seeds.in_range(s) for s in drawn)


@pytest.mark.parametrize("bad", [-1, seeds.SEED_LIMIT, 1.0, "1", [1]])
def test_every_seed_taker_refuses_by_the_one_rule(bad, tmp_path):
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        seeds.normalise(bad)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        pyedmd.random_positions(4, 0.01, seed=bad)
    gas = pyedmd.Gas(pyedmd.lattice_positions(4, 0.1), None, 0.1)
    with pytest.raises(ValueError, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        gas.thermostat = pyedmd.Andersen(kT=1.0, rate=1.0, seed=bad)
    assert gas.thermostat is None
    if isinstance(bad, int):
        with pytest.raises(config.ConfigError, match=r"seed must be an integer in "
                                                     r"\[0, 2\*\*64\)"):
            config.loads(f"seed = {bad}\n[stop]\nuntil = 1.0\n")
        with pytest.raises(SystemExit):
            cli.build_parser().parse_args(["demo", "--seed", str(bad)])


def test_a_seed_and_its_successor_stay_in_range():
    assert seeds.successor(5) == 6
    assert seeds.successor(LARGEST) == 0
    with pytest.raises(ValueError, match="seed must be"):
        seeds.successor(seeds.SEED_LIMIT)


def test_the_largest_seed_runs_the_demo(capsys):
    # the parser accepts it; its velocity seed (the next one) used to be refused
    assert cli.main(["demo", "--n", "30", "--collisions-per-disc", "1",
                     "--seed", str(LARGEST)]) == 0
    assert "error" not in capsys.readouterr().err


def test_the_largest_seed_builds_a_gravity_column():
    r = experiments.gravity_column(n=20, width=10.0, height=40.0, seed=LARGEST, equilibrate=1.0,
                                   production=1.0, nblocks=1)
    assert r["n"] == 20 and r["frames"] == 1


def test_generator_is_the_configurations_stream():
    # the radius spread of a configuration is drawn from stream 3 of its base seed
    cfg = config.loads("seed = 11\n[stop]\nuntil = 1.0\n"
                       "[[species]]\ncount = 50\nradius = 0.01\nradius_spread = 0.2\n")
    gas = config.build_gas(cfg)
    expected = 0.01 * seeds.generator(11, 3).uniform(0.8, 1.2, 50)
    assert np.array_equal(np.sort(gas.radii), np.sort(expected))
