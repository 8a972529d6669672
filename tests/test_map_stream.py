"""Maps streamed block by block to NetCDF, and the checks ``vibstab map`` makes first."""

from __future__ import annotations

import sys

import numpy as np
import pytest
import xarray as xr

from vibstab.cli import main
from vibstab.maps.dataset import map_dataset, write_netcdf
from vibstab.maps.plot import log_ticks, plot_gain_map
from vibstab.maps.stream import blocks, write_map

CASES = [
    ("velocity", {"zeta": np.geomspace(1e-3, 0.3, 7), "highpass": 2,
                  "alpha": np.geomspace(1.0, 1e3, 5)}),
    ("displacement", {"zeta": np.geomspace(1e-3, 0.3, 4), "tau": np.geomspace(1e-3, 0.3, 6)}),
    ("acceleration", {"zeta": [0.05], "highpass": 1, "alpha": np.geomspace(1, 100, 3),
                      "lowpass": 2, "beta": np.geomspace(10, 1e3, 4), "tau": [0.01, 0.1]}),
]


@pytest.mark.parametrize(("shape", "size"), [((3, 4), 8), ((5, 7, 2), 3), ((4,), 1),
                                             ((2, 3), 100), ((3, 5, 4), 12)])
def test_blocks_cover_the_grid_once(shape, size):
    seen = np.zeros(shape, dtype=int)
    for b in blocks(shape, size):
        assert seen[b].size <= max(size, shape[-1])
        seen[b] += 1
    assert np.all(seen == 1)


@pytest.mark.parametrize(("feedback", "kw"), CASES)
def test_streamed_file_is_the_in_memory_file(tmp_path, feedback, kw):
    ref = tmp_path / "ref.nc"
    out = tmp_path / "out.nc"
    write_netcdf(map_dataset(feedback, **kw), str(ref))
    steps: list[int] = []
    info = write_map(str(out), feedback, block=5, progress=steps.append, **kw)
    assert info["blocks"] == len(steps) > 1 and sum(steps) == info["configurations"]
    with xr.open_dataset(ref) as a, xr.open_dataset(out) as b:
        assert a.identical(b)


@pytest.mark.filterwarnings("ignore::ResourceWarning")
def test_streamed_on_dask_is_the_same_file(tmp_path):
    from distributed import Client, LocalCluster

    feedback, kw = CASES[0]
    write_map(str(tmp_path / "np.nc"), feedback, block=6, **kw)
    with (
        LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                     dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        steps: list[int] = []
        info = write_map(str(tmp_path / "dask.nc"), feedback, block=6, dask_client=client,
                         progress=steps.append, **kw)
    assert info["blocks"] == len(steps) == 7 and sum(steps) == 35  # one row of alpha each
    with xr.open_dataset(tmp_path / "np.nc") as a, xr.open_dataset(tmp_path / "dask.nc") as b:
        assert a.identical(b)


def _run(argv, capsys):
    status = main(["map", *argv])
    cap = capsys.readouterr()
    return status, cap.out, cap.err


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--out", "/nonexistent/dir/m.nc"], "existing folder"),
        (["--out", "{tmp}/m.csv"], ".nc or .nc4"),
        (["--out", "{tmp}"], ".nc"),
        (["--out", "{tmp}/m.nc", "--plot", "{tmp}/p.png"], "1 or 2 swept"),
        (["--out", "{tmp}/m.nc", "--alpha", "1:10:3", "--delay", "0.01:0.1:3",
          "--plot", "{tmp}/p.png", "--zeta", "0.01:0.1:3"], "sweeps 3"),
        (["--out", "{tmp}/m.nc", "--plot", "{tmp}/p.txt", "--zeta", "0.01:0.1:3"], ".png"),
        (["--out", "{tmp}/m.nc", "--lowpass", "10:100:3", "--error-plot", "{tmp}/e.png"],
         "tables cover"),
        (["--out", "{tmp}/m.nc", "--zeta", "1e-11:1e-3:4"], "[1e-09, 1000]"),
        (["--out", "{tmp}/m.nc", "--chunk", "0"], "--chunk"),
    ],
)
def test_refused_before_computing(tmp_path, capsys, argv, words):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    if "--zeta" not in argv:
        argv += ["--zeta", "0.05"]
    status, _, err = _run(["--feedback", "velocity", "--no-progress", *argv], capsys)
    lines = err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and words in lines[0]
    assert lines[0].startswith("vibstab map: error:") and "configurations" not in err
    assert list(tmp_path.iterdir()) == []


def test_missing_extra_is_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "h5netcdf", None)  # import raises ModuleNotFoundError
    status, _, err = _run(["--feedback", "velocity", "--zeta", "0.05", "--out",
                           str(tmp_path / "m.nc")], capsys)
    assert status == 2 and err.count("\n") == 1 and "[map]" in err and "Traceback" not in err


def test_one_dimensional_map_plots(tmp_path, capsys):
    png = tmp_path / "m.png"
    status, out, _ = _run(["--feedback", "velocity", "--highpass", "2", "--alpha", "10",
                           "--zeta", "1e-3:0.3:20", "--out", str(tmp_path / "m.nc"),
                           "--plot", str(png), "--error-plot", str(tmp_path / "e.png"),
                           "--no-progress"], capsys)
    assert status == 0 and png.stat().st_size > 0 and (tmp_path / "e.png").stat().st_size > 0
    assert "wrote" in out


def test_delay_map_error_plot(tmp_path, capsys):
    status, _, _ = _run(["--feedback", "displacement", "--zeta", "1e-3:0.3:6", "--delay",
                         "1e-3:0.3:5", "--out", str(tmp_path / "d.nc"), "--error-plot",
                         str(tmp_path / "e.png"), "--backend", "numpy", "--no-progress"], capsys)
    assert status == 0 and (tmp_path / "e.png").stat().st_size > 0


def test_colour_bar_labels_both_ends():
    assert log_ticks(1000.0, 1002.0)[0] == 1000.0 and log_ticks(1000.0, 1002.0)[-1] == 1002.0
    assert len(log_ticks(1000.0, 1200.0)) >= 3
    ds = map_dataset("acceleration", zeta=np.geomspace(0.01, 0.011, 4), highpass=1,
                     alpha=np.geomspace(100.0, 101.0, 5))  # g_max varies by about 10 %
    ax = plot_gain_map(ds)
    bar = ax.figure.axes[-1]
    labels = [t.get_text() for t in bar.get_yticklabels()]
    g = ds.max_gain.values
    assert len(labels) >= 3
    assert float(labels[0]) == pytest.approx(g.min(), rel=1e-3)
    assert float(labels[-1]) == pytest.approx(g.max(), rel=1e-3)
