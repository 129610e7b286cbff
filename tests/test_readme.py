"""The README's commands run as printed, in order, in an empty folder, at a small size.

Every line of the README's ``bash`` blocks is read (comments after ``#`` dropped).  A
``.venv/bin/hydrotheory`` line runs with its sizes shrunk by :data:`SMALL` (option -> small value),
everything else as printed, in one temporary folder holding only a link to this clone's ``.venv``;
``sweep NAME`` reads a tiny spec of that name in the folder (the packaged spec with 4 games per
task), and ``reproduce --quick`` also gets ``--episodes-per-phase``, ``--scan-episodes`` and
``--no-studies`` (the plan's other sizes stay quick).  A ``make TARGET`` line is checked with
``make -n`` in the clone (the targets exist; they are what the measured times of the README are
for), and ``pip install -e ".[EXTRA]"`` by the extra being declared in ``pyproject.toml``.

The fast test parses every command with the real parsers (no command runs); the slow one runs them.
"""
import re
import shlex
import subprocess
import tomllib
from pathlib import Path

import pytest

from hydrotheory.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
M = 4   # games per phase and per scan point at the small size

SMALL = {"--episodes": str(M), "--eval-episodes": str(M), "--episodes-per-phase": str(M), "--runs": "2",
         "--phases": "3", "--episode": str(M - 1), "--np": "1,400"}
REPRODUCE_SMALL = ["--episodes-per-phase", str(M), "--scan-episodes", str(M), "--no-studies", "--workers", "1"]


def readme_commands(text=None) -> list[str]:
    """The README's bash lines, comments dropped, in order."""
    text = README.read_text() if text is None else text
    lines = []
    for block in re.findall(r"^```bash\n(.*?)^```", text, flags=re.S | re.M):
        for line in block.splitlines():
            line = line.split(" #")[0].strip()
            if line and not line.startswith("#"):
                lines.append(line)
    return lines


def shrink(argv: list[str]) -> list[str]:
    """``argv`` with every option of :data:`SMALL` at its small value; ``/tmp/X`` made relative."""
    out = list(argv)
    for i, word in enumerate(out[:-1]):
        if word in SMALL:
            out[i + 1] = SMALL[word]
    out = [w[len("/tmp/"):] if w.startswith("/tmp/") else w for w in out]
    if out[1:2] == ["reproduce"]:
        out += REPRODUCE_SMALL
    return out


def _hydrotheory_lines():
    return [shlex.split(c) for c in readme_commands() if c.startswith(".venv/bin/hydrotheory ")]


def test_readme_has_the_commands_a_user_runs_first():
    cmds = readme_commands()
    assert cmds[0].split()[:2] == ["make", "kernels"]
    assert {"simulate", "train", "exploit", "movie", "reproduce"} <= {a[1] for a in _hydrotheory_lines()}


def test_every_readme_command_parses_with_the_real_options():
    parser = build_parser()
    for argv in _hydrotheory_lines():
        try:
            parser.parse_args(argv[1:])
        except SystemExit as e:
            pytest.fail(f"README command refused by its parser ({e.code}): {' '.join(argv)}")


def test_make_targets_and_extras_of_the_readme_exist():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for cmd in readme_commands():
        words = shlex.split(cmd)
        if words[0] == "make":
            r = subprocess.run(["make", "-n", *words[1:]], cwd=ROOT, capture_output=True, text=True)
            assert r.returncode == 0, f"{cmd}: {r.stderr}"
        elif "pip" in words and "install" in words:
            for extra in re.findall(r"\[([^\]]+)\]", cmd):
                assert set(extra.split(",")) <= set(extras), cmd


def _tiny_spec(name: str) -> str:
    from hydrotheory.sweep.spec import STUDIES_DIR

    text = (STUDIES_DIR / f"{name}.toml").read_text()
    return re.sub(r"^((?:eval_)?episodes|last) = \d+", lambda m: f"{m.group(1)} = {M}", text, flags=re.M)


@pytest.mark.slow
def test_readme_commands_run_in_order_in_an_empty_folder(tmp_path):
    (tmp_path / ".venv").symlink_to(ROOT / ".venv")
    for argv in _hydrotheory_lines():
        argv = shrink(argv)
        if argv[1] == "sweep":
            (tmp_path / argv[2]).write_text(_tiny_spec(argv[2]))
        r = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, f"{' '.join(argv)} exited {r.returncode}:\n{r.stderr[-2000:]}"
        for i, word in enumerate(argv[:-1]):
            if word in ("--out", "--trajectory", "--json"):
                wrote = tmp_path / argv[i + 1]
                gif = wrote.with_suffix(".gif") if argv[1] == "movie" else wrote   # "GIF if ffmpeg is missing"
                assert wrote.exists() or gif.exists(), f"{' '.join(argv)} wrote no {argv[i + 1]}"


def test_shrink_maps_sizes_and_keeps_the_rest():
    argv = shlex.split(".venv/bin/hydrotheory train --runs 3 --phases 6 --episodes-per-phase 5000 --seed 0 --out runs")
    assert shrink(argv) == [".venv/bin/hydrotheory", "train", "--runs", "2", "--phases", "3",
                            "--episodes-per-phase", str(M), "--seed", "0", "--out", "runs"]


def _outside_code(text: str) -> str:
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"`+[^`\n]*`+", "", text)


def test_readmes_escape_angle_bracket_quantities():
    """Outside code, no ``<`` of the project's own Markdown opens what a renderer reads as an HTML tag
    (``<T>/Tmax`` would show as ``/Tmax``)."""
    generated = sorted((ROOT / "paper_figures").rglob("*.md"))          # the READMEs the pipeline writes
    for path in [README, ROOT / "notebooks" / "README.md", *sorted((ROOT / "docs").glob("*.md")), *generated]:
        bare = re.findall(r"(?<!\\)<[A-Za-z/!?][^>\n]*>?", _outside_code(path.read_text()))
        assert not bare, f"{path.name}: {bare[:3]}"


def test_markdown_escape_escapes_tags_once_and_leaves_code_alone():
    from hydrotheory.core.markdown import markdown_escape

    text = "best <T>/Tmax, a < b, `x <T> y`, <br> and \\<T>"
    once = markdown_escape(text)
    assert once == "best \\<T>/Tmax, a < b, `x <T> y`, \\<br> and \\<T>"
    assert markdown_escape(once) == once


def test_a_goal_reached_only_at_a_small_size_says_so():
    from hydrotheory.reproduce.render import overruled_goals

    lines = ["- psro: G = 0.15, goal **reached**", "- mmd: G = 0.5, goal not reached", "other"]
    out = overruled_goals(lines, [("studies/schemes-paper", 30000, {"psro": False, "mmd": False})])
    assert "**reached at this small size only**" in out[0] and "schemes-paper/README.md" in out[0]
    assert out[0].endswith("**not reached**") and out[1:] == lines[1:]
    assert overruled_goals(lines, [("studies/x", 10, {"psro": True})]) == lines
