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


def test_library_parameter_names_become_the_flags_typed(capsys):
    """gh-issue-8: the library names ``model``; the CLI reports ``--model``."""
    from vibstab.cli import main
    from vibstab.rig import data_dir

    assert main(["fit", str(data_dir() / "power_amp.csv"), "--model", "notch"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert err[0].startswith("vibstab fit: error: --model must be"), err


def test_a_negative_range_reaches_its_check(tmp_path, capsys):
    # argparse would read "-1:1000:30" as an option ("expected one argument"); the
    # value must reach the range check, which says what is allowed
    out = tmp_path / "m.nc"
    status = main(["map", "--feedback", "velocity", "--highpass", "2", "--alpha",
                   "-1:1000:30", "--zeta", "0.01:0.1:3", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert status == 2
    assert err.startswith("vibstab map: error: --alpha must be a number > 0 or START:STOP:NUM")
    assert "(got '-1:1000:30')" in err
    assert len(err.splitlines()) == 1 and not out.exists()
    status = main(["limit", "--feedback", "velocity", "--zeta", "-inf"])
    assert status == 2
    assert "--zeta must be a number in [1e-09, 1000] (got '-inf')" in capsys.readouterr().err
