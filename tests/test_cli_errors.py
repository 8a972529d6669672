"""Errors on files named on the command line: one line on stderr, exit status 2."""

from vibstab.cli import main


def test_unwritable_map_output_is_one_line(tmp_path, capsys):
    out = tmp_path / "missing-folder" / "map.nc"
    status = main(
        ["map", "--feedback", "velocity", "--highpass", "2", "--alpha", "10",
         "--zeta", "0.1", "--out", str(out), "--no-progress"]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert err[-1].startswith("vibstab map: error:")
    assert "Traceback" not in "\n".join(err)
