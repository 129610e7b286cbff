"""The compiled-kernel cache follows the kernels' sources, and only them (hydrotheory.core.jit)."""
import os

import numba
import pytest

from hydrotheory.core import jit as _jit


def _tree(root, files):
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


def test_hash_changes_with_any_file_and_only_then(tmp_path):
    files = {"a.py": "x = 1\n", "sub/b.py": "y = 2\n", "data.toml": "z = 3\n"}
    one = _jit.source_hash(_tree(tmp_path / "one", files))
    assert one == _jit.source_hash(_tree(tmp_path / "two", files))
    edited = dict(files, **{"sub/b.py": "y = 3\n"})
    assert one != _jit.source_hash(_tree(tmp_path / "three", edited))
    renamed = {"a.py": "x = 1\n", "sub/c.py": "y = 2\n", "data.toml": "z = 3\n"}
    assert one != _jit.source_hash(_tree(tmp_path / "four", renamed))
    not_source = dict(files, **{"data.toml": "z = 4\n"})
    assert one == _jit.source_hash(_tree(tmp_path / "five", not_source))


def test_cache_dir_is_keyed_on_the_installed_sources(monkeypatch):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    monkeypatch.setattr(numba.config, "DISABLE_JIT", False)
    _jit._package_cache_dir()
    assert numba.config.CACHE_DIR.endswith("numba-" + _jit.source_hash(_jit._PACKAGE, _jit.kernel_sources()))


_PACKAGE_FILES = {
    "core/jit.py": "import numba\n",
    "physics/flow.py": "from hydrotheory.core.jit import jit\nfrom hydrotheory.physics import consts\n",
    "physics/consts.py": "from hydrotheory.core.params import (\n    RC,\n    TAU)\nX = 1\n",
    "core/params.py": "RC = 1\n",
    "sim/loop.py": "import hydrotheory.physics.flow\nfrom hydrotheory.core.jit import jit  # a kernel\n",
    "figures/plot.py": "from hydrotheory.sim.loop import run\nfrom hydrotheory.core.params import RC\n",
    "commands/cmd.py": "from hydrotheory.figures import plot\n",
}


def test_kernel_sources_are_the_import_closure_of_the_kernel_modules(tmp_path):
    root = _tree(tmp_path / "pkg", _PACKAGE_FILES)
    got = {str(p.relative_to(root)) for p in _jit.kernel_sources(root)}
    # consts is reached through "from hydrotheory.physics import consts", params through a
    # parenthesised import spanning lines; nothing imports the figure or the command.
    assert got == {"core/jit.py", "physics/flow.py", "physics/consts.py", "core/params.py", "sim/loop.py"}


def test_an_edit_outside_the_kernels_keeps_the_cache_and_one_inside_starts_a_new_one(tmp_path):
    def key(files, name):
        root = _tree(tmp_path / name, files)
        return _jit.source_hash(root, _jit.kernel_sources(root))

    one = key(_PACKAGE_FILES, "one")
    assert key(dict(_PACKAGE_FILES, **{"figures/plot.py": "Y = 2\n"}), "figure") == one
    assert key(dict(_PACKAGE_FILES, **{"commands/cmd.py": "Z = 3\n"}), "command") == one
    assert key(dict(_PACKAGE_FILES, **{"core/params.py": "RC = 2\n"}), "params") != one
    assert key(dict(_PACKAGE_FILES, **{"physics/consts.py": "X = 2\n"}), "consts") != one


def test_is_cached_reads_the_index_numba_names_after_module_and_function(tmp_path, monkeypatch):
    from hydrotheory.sim.recognisers import episode_labels, run_spans
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    assert not _jit.is_cached(episode_labels)
    (tmp_path / "sim_0a1b").mkdir()
    (tmp_path / "sim_0a1b" / "recognisers.episode_labels-372.py311.nbi").write_bytes(b"")
    assert _jit.is_cached(episode_labels) and not _jit.is_cached(run_spans)


@pytest.mark.slow
def test_a_first_run_compiles_the_labels_aside_into_the_cache_the_game_reads(tmp_path):
    """In an empty cache: labels_aside starts a process, which leaves the labels' index where
    is_cached finds it; then labels_aside starts nothing."""
    import subprocess
    import sys
    code = ("from hydrotheory.commands.warm import labels_aside; p = labels_aside(); "
            "print(p is not None, p.wait() if p else -1); q = labels_aside(); print(q is None)")
    out = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path)),
                         capture_output=True, text=True, check=True).stdout.split()
    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("one core: nothing is compiled aside")
    assert out == ["True", "0", "True"]
    assert list(tmp_path.glob("*/recognisers.episode_labels-*.nbi"))


@pytest.mark.slow
def test_make_kernels_leaves_every_part_in_the_cache_including_what_compiled_aside(tmp_path):
    """From an empty cache, warm_kernels (the learner compiled in a process aside on two cores)
    leaves the learner's, the labels' and the lockstep kernels where a later process loads them."""
    import subprocess
    import sys
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    subprocess.run([sys.executable, "-m", "hydrotheory.commands.warm"], env=env, capture_output=True, check=True)
    code = ("from hydrotheory.core.jit import is_cached; from hydrotheory.learning.training import learn_episode; "
            "from hydrotheory.sim.recognisers import episode_labels; from hydrotheory.sim.lockstep import run_lockstep; "
            "from hydrotheory.commands.warm import _aside; "
            "print(all(is_cached(k) for k in (learn_episode, episode_labels, run_lockstep)), "
            "_aside('learner', learn_episode) is None)")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "True"]
