"""The compiled-kernel cache follows every source file of the package (hydrotheory.core.jit)."""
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
    assert numba.config.CACHE_DIR.endswith("numba-" + _jit.source_hash())
