"""``vibstab examples DIR``: the shipped files are copied, and the README's commands run
on the copies as written (issue 12)."""

import json
import os

from vibstab.cli import main
from vibstab.rig.rigfile import data_dir


def test_examples_copies_every_shipped_file(tmp_path, capsys):
    out = tmp_path / "ex"
    assert main(["examples", str(out)]) == 0
    listed = capsys.readouterr().out.split()
    shipped = sorted(p.name for p in data_dir().iterdir() if p.suffix in (".toml", ".csv"))
    assert sorted(os.path.basename(p) for p in listed) == shipped
    assert {"section5_rig.toml", "section5_rig_10hz.toml", "power_amp.csv",
            "section5_open_loop.csv"} <= set(shipped)
    for name in shipped:
        assert (out / name).read_bytes() == (data_dir() / name).read_bytes()


def test_commands_run_on_the_copies(tmp_path, capsys, monkeypatch):
    assert main(["examples", str(tmp_path), "--force"]) == 0
    capsys.readouterr()
    monkeypatch.chdir(tmp_path)
    assert main(["analyse", "section5_rig_10hz.toml", "--json"]) == 0
    ten = json.loads(capsys.readouterr().out)["max_gain_si"]
    assert main(["analyse", "section5_rig.toml", "--json"]) == 0
    one = json.loads(capsys.readouterr().out)["max_gain_si"]
    assert ten < one / 3  # Figs 8b/c: the higher cut-off lowers the limit
    assert main(["analyse", "--measured-open-loop", "section5_open_loop.csv"]) == 0
    assert "measured open loop" in capsys.readouterr().out


def test_existing_files_are_not_overwritten(tmp_path, capsys):
    (tmp_path / "power_amp.csv").write_text("mine")
    assert main(["examples", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "power_amp.csv" in err and "--force" in err
    assert (tmp_path / "power_amp.csv").read_text() == "mine"
    assert not (tmp_path / "section5_rig.toml").exists()
