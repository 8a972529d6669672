"""`vibstab paper`: the real command, results.json schema, one audit entry per reference."""

import json
import re

import pytest

from vibstab.cli import main
from vibstab.paper.audit import REQUIRED_REFS

TABLE_KEYS = ["table", "feedback", "highpass_filters", "zeta", "alpha", "tau", "gain_unit",
              "approx_max_gain", "exact_max_gain", "approx_critical_frequency",
              "exact_critical_frequency", "source"]
VERDICTS = {"holds", "holds with conditions", "does not hold"}
DERIVED = {("acceleration", n) for n in range(3, 7)} | {("velocity", n) for n in range(4, 7)} | {
    ("displacement", n) for n in range(5, 7)}
"""The cells of Tables 1 and 2 that the paper leaves blank ("—")."""


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    # the real command; a reduced set of figures keeps the test fast (tables and audit asked)
    status = main(["paper", "--out", str(out), "--only", "fig2b,fig4a,audit", "--jobs", "1"])
    assert status == 0
    return out, json.loads((out / "results.json").read_text(encoding="utf-8"))


def test_files_written(built):
    out, _ = built
    for name in ("report.html", "results.json", "fig2b.png", "fig2b.svg", "fig4a.png",
                 "fig4a.svg"):
        assert (out / name).stat().st_size > 0
    html = (out / "report.html").read_text(encoding="utf-8")
    assert html.count("data:image/png;base64,") == 2
    assert "Fig. 4 caption" in html and "Table 3" in html
    # a table of contents whose every link has its anchor; long tables collapsed
    links = re.findall(r"<a href='#([^']+)'>", html)
    assert {"audit", "section5", "eq16", "tables12", "table3", "fig2b", "fig4a"} <= set(links)
    for anchor in links:
        assert f"id='{anchor}'" in html, anchor
    assert html.count("<details") >= 4
    # in view above the collapsed Tables 1-2: each non-trivial cell's worst point
    view = html.split("id='tables12-table'")[1].split("<details")[0]
    assert "unconditionally stable" not in view and view.count("<tr>") == 15 + 1
    assert "-10.1 %" in view  # acceleration, 6 filters, alpha = 10, zeta = 0.05


def test_results_schema(built):
    _, res = built
    assert list(res) == ["tables", "audit", "figures"]
    assert {r["table"] for r in res["tables"]} == {"1", "2", "3"}
    for r in res["tables"]:
        assert list(r) == TABLE_KEYS
        assert r["source"] in ("paper", "derived")
        assert (r["source"] == "derived") == (r["table"] != "3" and (
            (r["feedback"], r["highpass_filters"]) in DERIVED))
        assert r["gain_unit"] in ("g/m", "g/c_crit", "g/k")
        assert (r["tau"] is None) == (r["table"] != "3")
        assert (r["alpha"] is None) == (r["table"] == "3")
    # each (table 1/2) parameter point: alpha x zeta, 0..6 filters, 3 feedbacks
    t1 = [r for r in res["tables"] if r["table"] == "1"]
    assert len(t1) == 3 * 7 * 9
    assert {r["highpass_filters"] for r in t1} == set(range(7))
    assert len([r for r in res["tables"] if r["table"] == "3"]) == 27
    for e in res["audit"]:
        assert list(e) == ["ref", "claim", "verdict", "evidence"]
        assert e["verdict"] in VERDICTS
        assert any(ch.isdigit() for ch in e["evidence"])
    assert [f["id"] for f in res["figures"]] == ["fig2b", "fig4a"]
    for f in res["figures"]:
        assert list(f) == ["id", "files", "parameters"]
        assert f["files"] == [f"{f['id']}.png", f"{f['id']}.svg"]
    assert "alpha = 10 (not stated in the paper)" in res["figures"][1]["parameters"]["assumed"]


@pytest.mark.parametrize("ref", REQUIRED_REFS)
def test_audit_covers_reference(built, ref):
    _, res = built
    assert any(e["ref"] == ref for e in res["audit"])


def _entries(res, ref):
    return [e for e in res["audit"] if e["ref"] == ref]


def test_audit_key_verdicts(built):
    _, res = built
    assert [e["verdict"] for e in _entries(res, "Eq. 6a")] == ["holds"]
    assert [e["verdict"] for e in _entries(res, "Fig. 4 caption")] == ["does not hold"] * 3
    assert [e["verdict"] for e in _entries(res, "Eq. 15 (text)")] == ["does not hold"]
    assert all(e["verdict"] == "holds with conditions" for e in _entries(res, "Fig. 2b"))
    eq18 = _entries(res, "Eq. 18")[0]
    assert eq18["verdict"] == "holds with conditions" and "zeta << tau" in eq18["evidence"]
    t1 = _entries(res, "Table 1")
    assert len(t1) == 12 and all(e["verdict"] != "does not hold" for e in t1)
    # Section 5: stated over the assumed-corner range; Fig. 8a's verdicts match their evidence
    assert [e["verdict"] for e in _entries(res, "Fig. 8")] == [
        "holds", "does not hold", "holds with conditions", "holds with conditions"]
    assert "1.06 to 9.98" in _entries(res, "Fig. 8")[1]["evidence"]
    eq15 = _entries(res, "Eq. 15 (text)")[0]["evidence"]
    assert "exactly those with tau > 2 zeta/pi" in eq15 and "-0.255 %" in eq15


def test_audit_table_cells_match_rows(built):
    _, res = built
    rows = [r for r in res["tables"] if r["table"] == "1" and r["feedback"] == "velocity"
            and r["highpass_filters"] == 2 and r["alpha"] == 10.0 and r["zeta"] == 0.05]
    assert rows[0]["exact_max_gain"] == pytest.approx(10.10298971, rel=1e-8)
    entry = next(e for e in _entries(res, "Table 1") if "velocity feedback, 2" in e["claim"])
    assert "-1.02 %" in entry["evidence"]


def test_only_figures_skips_tables_and_expands_groups(tmp_path, capsys):
    assert main(["paper", "--out", str(tmp_path), "--only", "fig9", "--jobs", "1",
                 "--quiet"]) == 0
    res = json.loads((tmp_path / "results.json").read_text(encoding="utf-8"))
    assert res["tables"] == [] and res["audit"] == []
    assert [f["id"] for f in res["figures"]] == ["fig9a", "fig9b"]
    assert "audit" not in capsys.readouterr().out


def test_only_checks_ids_before_any_work(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["paper", "--out", str(out), "--only", "fig4,fig7a"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fig7a" in err and "fig4a" in err and "tables" in err
    assert not out.exists()


def test_bad_arguments_exit_2(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["paper", "--out", str(f)]) == 2
    assert main(["paper", "--out", str(tmp_path / "o"), "--jobs", "0"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "--jobs" in err


def test_readme_paper_numbers_are_the_command_s(built):
    """The audit summary and Section 5 numbers of the README and the guide are the code's."""
    from pathlib import Path

    import vibstab as vs
    from vibstab.paper.section5 import rig_loop

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text(encoding="utf-8")
    guide = (root / "docs" / "guide" / "paper.md").read_text(encoding="utf-8")
    _, res = built
    n = {v: sum(e["verdict"] == v for e in res["audit"]) for v in VERDICTS}
    assert (f"Audit summary ({len(res['audit'])} claims: {n['holds']} hold, "
            f"{n['holds with conditions']} hold with conditions, {n['does not hold']} do not "
            "hold)") in readme
    g1 = vs.stability_limits(rig_loop("velocity", 1.0)).max_gain_si
    g10 = vs.stability_limits(rig_loop("velocity", 10.0)).max_gain_si
    assert f"max_gain_si   # {g1:.6g}... N s/m" in readme
    assert f"{g10:.4g} N s/m (Fig. 9b)" in guide
    assert f"{g1:.4g} N s/m (Fig. 9a)" in guide
    assert (f"Audit summary ({len(res['audit'])} claims: {n['holds']} hold, "
            f"{n['holds with conditions']} hold with conditions, {n['does not hold']} do not "
            "hold)") in guide
