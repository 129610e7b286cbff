"""``hydrotheory verify``: the subcommand contract, its table, JSON and Markdown outputs."""
import argparse
import json

from hydrotheory.commands import verify


def _parser():
    parser = argparse.ArgumentParser(prog="hydrotheory")
    verify.register(parser.add_subparsers(dest="command"))
    return parser


def test_register_contract():
    args = _parser().parse_args(["verify", "--json", "a.json", "--markdown", "b.md"])
    assert args.func is verify.run and args.json == "a.json" and args.markdown == "b.md"


def test_run_writes_json_and_markdown(tmp_path, capsys):
    out_json, out_md = tmp_path / "sub" / "audit.json", tmp_path / "audit.md"
    args = _parser().parse_args(["verify", "--json", str(out_json), "--markdown", str(out_md),
                                 "--equation", "(C8)", "--equation", "(C2)"])
    assert verify.run(args) == 0
    records = json.loads(out_json.read_text())
    assert [r["equation"] for r in records] == ["(C2)", "(C8)"]
    assert {r["status"] for r in records} == {"holds", "erratum"}
    assert records[1]["corrected"].startswith("phi_e'")
    assert "| (C8) |" in out_md.read_text()
    assert "erratum" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["audit.json", "audit.md", "sub"]


def test_unknown_equation_is_an_error(capsys):
    assert verify.run(_parser().parse_args(["verify", "--equation", "(Z9)"])) == 2
    assert "no equation" in capsys.readouterr().err
