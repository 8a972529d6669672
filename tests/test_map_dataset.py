"""Map datasets, NetCDF, the Dask path and the ``vibstab map`` command."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

import vibstab as vs
from vibstab.cli import main
from vibstab.maps.dataset import map_dataset, parse_spec, write_netcdf

KW = {
    "zeta": np.geomspace(1e-3, 0.1, 6),
    "highpass": 2,
    "alpha": np.geomspace(1.0, 1e3, 7),
    "tau": np.array([0.01, 0.1]),
}


def test_parse_spec():
    assert parse_spec("--x", "0.5").tolist() == [0.5]
    np.testing.assert_allclose(parse_spec("--x", "1:1000:4"), [1, 10, 100, 1000])
    for bad in ("abc", "1:2", "0:1:3", "1:2:0", "-1", "1:2:x", "inf"):
        with pytest.raises(vs.ParameterError, match="--x"):
            parse_spec("--x", bad)


def test_dataset_dims_attrs_and_values():
    ds = map_dataset("velocity", **KW)
    assert ds.max_gain.dims == ("zeta", "alpha", "tau")
    assert ds.attrs["feedback"] == "velocity" and ds.attrs["gain_unit"] == "g/c_crit"
    assert "2 high-pass" in ds.attrs["chain"] and ds.attrs["scalar_fallbacks"] == 0
    pt = ds.isel(zeta=2, alpha=3, tau=1)
    loop = vs.make_loop("velocity", float(pt.zeta), highpass=2, alpha=float(pt.alpha),
                        delay=float(pt.tau))
    lim = vs.stability_limits(loop)
    assert float(pt.max_gain) == pytest.approx(lim.max_gain, rel=1e-10)
    assert float(pt.critical_frequency) == pytest.approx(lim.critical_frequency, rel=1e-10)
    one = map_dataset("velocity", zeta=[0.05], highpass=1, alpha=[10.0])
    assert float(one.zeta) == 0.05 and bool(one.stable_for_all_gains)
    assert math.isinf(float(one.max_gain)) and math.isnan(float(one.critical_frequency))
    with pytest.raises(vs.ParameterError, match="alpha"):
        map_dataset("velocity", zeta=[0.05], highpass=1)
    with pytest.raises(vs.ParameterError, match="beta"):
        map_dataset("velocity", zeta=[0.05], beta=[1.0])


def test_netcdf_round_trip(tmp_path):
    ds = map_dataset("displacement", zeta=np.geomspace(1e-3, 0.1, 4), highpass=3,
                     alpha=np.geomspace(1.0, 100.0, 5))
    path = tmp_path / "m.nc"
    write_netcdf(ds, str(path))
    with xr.open_dataset(path) as back:
        np.testing.assert_array_equal(back.max_gain.values, ds.max_gain.values)
        assert back.attrs["feedback"] == "displacement"
        assert back.max_gain.attrs["units"] == "g/k"
        np.testing.assert_array_equal(back.stable_for_all_gains.values.astype(bool),
                                      ds.stable_for_all_gains.values)


# distributed's in-process cluster may warn about the event loop or ports on some
# platforms; those warnings do not concern the computation tested here.
@pytest.mark.filterwarnings("ignore::ResourceWarning")
def test_dask_local_cluster_identical_to_numpy():
    from distributed import Client, LocalCluster

    ref = map_dataset("velocity", **KW)
    with (
        LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                     dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        steps: list[int] = []
        got = map_dataset("velocity", chunk=8, dask_client=client, progress=steps.append, **KW)
    assert len(steps) > 1 and sum(steps) == ref.max_gain.size  # one step per finished block
    for name in ("max_gain", "critical_frequency", "stable_for_all_gains"):
        np.testing.assert_array_equal(got[name].values, ref[name].values)
    assert got.max_gain.dims == ref.max_gain.dims


def test_cli_map_writes_netcdf_and_plot(tmp_path, capsys):
    out = tmp_path / "v.nc"
    png = tmp_path / "v.png"
    status = main(["map", "--feedback", "velocity", "--highpass", "2", "--alpha", "1:1000:9",
                   "--zeta", "1e-3:0.3:8", "--out", str(out), "--plot", str(png)])
    assert status == 0
    text = capsys.readouterr()
    assert "72 configurations" in text.out and "us each" in text.out
    assert "72 configurations" in text.err  # grid size, before the progress bar
    with xr.open_dataset(out) as ds:
        assert dict(ds.sizes) == {"zeta": 8, "alpha": 9}
        assert ds.attrs["gain_unit"] == "g/c_crit"
    assert png.stat().st_size > 0


def test_cli_map_delay_and_lowpass(tmp_path):
    out = tmp_path / "d.nc"
    status = main(["map", "--feedback", "acceleration", "--zeta", "0.05", "--delay",
                   "1e-3:0.3:5", "--lowpass", "10:100:3", "--out", str(out), "--no-progress"])
    assert status == 0
    with xr.open_dataset(out) as ds:
        assert ds.max_gain.dims == ("beta", "tau")
        g = float(ds.max_gain.isel(beta=1, tau=2))
        loop = vs.make_loop("acceleration", 0.05, lowpass=[float(ds.beta[1])],
                            delay=float(ds.tau[2]))
        assert g == pytest.approx(vs.stability_limits(loop).max_gain, rel=1e-10)


@pytest.mark.parametrize(
    "argv",
    [
        ["--zeta", "abc"],
        ["--zeta", "1:2"],
        ["--zeta", "0.05", "--highpass", "2"],
        ["--zeta", "0.05", "--highpass", "0", "--alpha", "3"],
        ["--zeta", "0.05", "--delay", "-1"],
        ["--zeta", "0.05", "--chunk", "x"],
    ],
)
def test_cli_map_bad_spec_one_line_exit_2(tmp_path, capsys, argv):
    status = main(["map", "--feedback", "velocity", "--out", str(tmp_path / "x.nc"), *argv])
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("vibstab map: error:")
    assert not (tmp_path / "x.nc").exists()
