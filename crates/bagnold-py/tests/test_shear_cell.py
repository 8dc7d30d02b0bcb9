"""The Python module: the seed cell from a profile, stepped; its columns are read-only NumPy
views of the Rust columns (no copy: they change in place after a step), the summary a dict."""

import pathlib

import numpy as np
import pytest

import bagnold

ROOT = pathlib.Path(__file__).resolve().parents[3]
PROFILE = ROOT / "profiles" / "seed-dense.toml"


def test_columns_are_read_only_views_that_follow_the_run():
    cell = bagnold.ShearCell.from_profile(str(PROFILE))
    n = len(cell)
    x, y, z = cell.positions
    vx, _, _ = cell.velocities
    for a in (x, y, z, vx, cell.radii):
        assert a.shape == (n,) and a.dtype == np.float64
        assert a.flags.owndata is False
        assert a.flags.writeable is False
    assert cell.kinds.dtype == np.uint8 and cell.kinds.shape == (n,)
    with pytest.raises(ValueError):
        x[0] = 1.0
    before = x.copy()
    cell.step(200)
    # The same array object now shows the new positions: a view, not a copy.
    assert not np.array_equal(before, x)
    assert np.all(np.isfinite(x))
    # The bottom platform moves at -V (2.6 m/s in this profile).
    assert np.isclose(vx[cell.groups == 1], -2.6).all()
    # Forces too stay views of the live columns through a summary (which records the
    # contacts with an extra pass and puts the forces back) and further steps.
    fx, fy, fz = cell.forces
    cell.summary()
    cell.step(50)
    for view, now in zip((fx, fy, fz), cell.forces):
        assert view.tobytes() == now.tobytes()
    assert np.any(fz != 0.0)


def test_summary_and_sigma_n():
    cell = bagnold.ShearCell.from_profile(str(PROFILE))
    cell.step(100)
    cell.set_sigma_n(1900.0)
    cell.step(50)
    s = cell.summary()
    for key in ("void_ratio", "shear_rate_per_s", "gamma_dot_d_m_per_s", "strain", "steps"):
        assert key in s
    assert s["sigma_n_target_pa"] == 1900.0
    assert s["steps"] == 150
    with pytest.raises(ValueError, match="sigma_n_pa"):
        cell.set_sigma_n(-1.0)
    with pytest.raises(ValueError, match="speed"):
        bagnold.ShearCell.from_profile_str("[drive]\nsigma_n_pa = 1.0\nspeed = 2.0\n")
