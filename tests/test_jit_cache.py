"""The compiled-kernel cache follows the kernels' sources, and only them (hydrotheory.core.jit)."""
import numba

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
