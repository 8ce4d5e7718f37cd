import json

import numpy as np
import pytest

from common import PA10
from ftw.measure import grid_areas
from ftw.robot import symmetric_limits
from ftw.sweep import COLUMNS, LIMIT_COLUMNS, Lattice, read_sweep, sweep

SMALL = Lattice((10.0, 25.0, 40.0), (20.0, 45.0), (15.0, 40.0))


def test_default_lattice_is_the_papers():
    lattice = Lattice.from_range()
    assert len(lattice.designs) == 2160
    assert lattice.designs[0].tolist() == [5, 5, 5] and lattice.designs[-1].tolist() == [90, 50, 60]


def test_sweep_equals_designs_evaluated_one_at_a_time():
    result = sweep(PA10, SMALL, resolution=80, workers=2)
    for design, row in zip(result.designs, result.areas, strict=True):
        single = grid_areas(PA10, symmetric_limits(PA10, design), resolution=80)
        cell = single.details["cell"] ** 2
        expected = np.array([single.A0, single.AF, *single.Ai])
        assert np.abs(row - expected).max() <= 2 * cell + 1e-12, design
        assert result.A0max == pytest.approx(single.A0max)


def test_interrupted_sweep_resumes(tmp_path):
    from common import stop_after

    journal = tmp_path / "s.partial"
    with pytest.raises(KeyboardInterrupt):
        sweep(PA10, SMALL, resolution=60, workers=1, journal=journal, progress=stop_after(3))
    assert len(list(journal.glob("chunk-*.npz"))) == 3
    seen = []
    resumed = sweep(
        PA10, SMALL, resolution=60, workers=1, journal=journal, progress=lambda d, t: seen.append(d)
    )
    assert seen[0] == 3  # three chunks came from the journal
    fresh = sweep(PA10, SMALL, resolution=60, workers=1)
    assert np.array_equal(resumed.areas, fresh.areas)
    assert not journal.exists()


def test_write_and_read_back(tmp_path):
    result = sweep(PA10, SMALL, resolution=40, workers=1)
    csv_path, json_path = result.write(tmp_path / "s.csv")
    header = csv_path.read_text().splitlines()[0].split(",")
    assert header == COLUMNS + LIMIT_COLUMNS
    back = read_sweep(csv_path)
    assert np.array_equal(back.areas, result.areas) and np.array_equal(back.pareto, result.pareto)
    assert json.loads(json_path.read_text())["meta"]["resolution"] == 40
    assert np.array_equal(read_sweep(json_path).designs, result.designs)


def test_lattice_outside_physical_range_is_refused():
    from ftw import FtwInputError

    with pytest.raises(FtwInputError, match="--to|to"):
        sweep(PA10, Lattice.from_range((5, 5, 5), (100, 50, 60), 5), resolution=20)


def test_sweep_of_listed_asymmetric_limits():
    from ftw.measure.exact import exact_areas

    limits = np.array(
        [[[-0.06, 19.18], [-76.1, 101.94], [-96.01, 87.0]], [[-20.0, 20.0], [50.0, 130.0], [50.0, 130.0]]]
    )
    exact = sweep(PA10, limits=limits, method="exact", workers=1)
    assert np.isnan(exact.designs[0]).all() and exact.designs[1].tolist() == [20, 40, 40]
    for k in range(2):
        one = exact_areas(PA10, np.radians(limits[k]), boundaries=False)
        assert np.allclose(exact.areas[k], [one.A0, one.AF, *one.Ai], rtol=0, atol=1e-12)
    grid = sweep(PA10, limits=limits, resolution=60, workers=1)
    lattice = sweep(PA10, Lattice((20.0,), (40.0,), (40.0,)), resolution=60, workers=1)
    assert np.allclose(grid.areas[1], lattice.areas[0], atol=2 * lattice.meta["cell"] ** 2)
    one = grid_areas(PA10, np.radians(limits[0]), resolution=60)
    assert np.allclose(grid.areas[0], [one.A0, one.AF, *one.Ai])


def test_listed_limits_files(tmp_path):
    from ftw import FtwInputError
    from ftw.sweep import read_limits

    path = tmp_path / "l.csv"
    path.write_text("lower1,lower2,lower3,upper1,upper2,upper3\n-10,40,40,10,130,130\n")
    assert read_limits(path).tolist() == [[[-10, 10], [40, 130], [40, 130]]]
    path.write_text("a,b\n1,2\n")
    with pytest.raises(FtwInputError, match="lower1"):
        read_limits(path)
    with pytest.raises(FtwInputError, match="physical"):
        sweep(PA10, limits=[[[-100, 10], [40, 130], [40, 130]]], method="exact")
