"""Files on disk: atomic writes, checksums, checks of output locations, folder swaps.

Writes go to a temporary name in the target folder and are renamed over the
target (``os.replace``), so an interrupted program leaves the old file or the
new one, never half a file.  The temporary name carries the writer's process
id (``.NAME.PID.XXXXXXXX.tmp``), so :func:`remove_stale_temps` can tell the
leftovers of a dead process from the files of a live one.  Files get the mode
``0666 & ~umask``, as ``open`` would give them (``mkstemp`` creates 0600).

Every ``OSError`` met while writing becomes a :class:`StorageError` naming the
file and the problem (``No space left on device``, ``Permission denied``), which
the command line prints as one line.
"""
from __future__ import annotations

import contextlib
import ctypes
import errno
import hashlib
import io
import json
import os
import re
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from hydrotheory.core.errors import HydrotheoryError, StorageError

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_savez", "file_record", "bytes_record", "record_problem",
           "array_checksum", "sealed_savez", "read_sealed_npz", "read_bytes", "read_text", "check_output_file", "check_output_dir", "remove_stale_temps",
           "swap_dirs", "staging_dir", "differences", "link_tree", "json_seal", "sealed_json_text", "read_sealed_json", "process_alive", "TMP_SUFFIX"]

TMP_SUFFIX = ".tmp"
_TMP_NAME = re.compile(r"^\..*\.(\d+)\.[A-Za-z0-9_]{8}\.tmp$")


def _umask() -> int:
    """The process umask, read without changing it where Linux allows (threads may be writing)."""
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _storage_error(path, exc: OSError) -> StorageError:
    return StorageError(f"{path}: cannot write ({exc.strerror or exc})", exc.errno)


def atomic_write_bytes(path, data: bytes) -> dict:
    """Write ``data`` to ``path`` atomically; returns its :func:`file_record`."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name[:80]}.{os.getpid()}.", suffix=TMP_SUFFIX)
    except OSError as exc:
        raise _storage_error(path, exc) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            os.fchmod(fh.fileno(), 0o666 & ~_umask())
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _storage_error(path, exc) from None
        raise
    return bytes_record(data)


def atomic_write_text(path, text: str) -> dict:
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_savez(path, **arrays) -> dict:
    """``np.savez`` to ``path`` atomically; object arrays are refused (no pickle)."""
    for key, arr in arrays.items():
        if np.asarray(arr).dtype == object:
            raise TypeError(f"array {key!r} has dtype object; refusing to pickle")
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return atomic_write_bytes(path, buf.getvalue())


# -- checksums ---------------------------------------------------------------------------------
def bytes_record(data: bytes) -> dict:
    """The :func:`file_record` of ``data`` once written."""
    return {"size": len(data), "sha256": hashlib.sha256(data).hexdigest()}


def file_record(path) -> dict:
    """``{"size": bytes, "sha256": hex}`` of a file, as manifests store it."""
    h, size = hashlib.sha256(), 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
            size += len(block)
    return {"size": size, "sha256": h.hexdigest()}


def record_problem(path, record) -> str | None:
    """What is wrong with ``path`` against its stored ``record`` (None: intact)."""
    path = Path(path)
    if not isinstance(record, dict) or not {"size", "sha256"} <= set(record):
        return "no valid checksum recorded"
    if not path.is_file():
        return "missing"
    try:
        got = file_record(path)
    except OSError as exc:
        return f"unreadable ({exc.strerror})"
    if got["size"] != record["size"]:
        return f"size {got['size']} bytes, recorded {record['size']}"
    if got["sha256"] != record["sha256"]:
        return "SHA-256 differs from the recorded one"
    return None


def array_checksum(arrays: dict) -> str:
    """SHA-256 over the names, dtypes, shapes and bytes of ``arrays`` (the seal of a cached .npz)."""
    h = hashlib.sha256()
    for key in sorted(arrays):
        a = np.ascontiguousarray(arrays[key])
        h.update(f"{key}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def sealed_savez(path, **arrays) -> dict:
    """:func:`atomic_savez` with a ``checksum`` entry over the other arrays, which
    :func:`read_sealed_npz` checks: a cache file that tells when it is damaged."""
    return atomic_savez(path, checksum=np.array(array_checksum(arrays)), **arrays)


def read_sealed_npz(path, unsealed_ok: bool = False) -> tuple[dict | None, str | None]:
    """The arrays of a file written by :func:`sealed_savez` (its ``checksum`` removed) and None, or
    None and what is wrong with it: missing, not a zip archive (truncated, bit-flipped: the zip
    CRC), unreadable, or a checksum that does not match.  ``unsealed_ok``: a readable file from
    before the seal (no ``checksum``; its zip CRCs passed) is accepted."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        return None, "missing"
    except (zipfile.BadZipFile, zipfile.LargeZipFile) as exc:
        return None, f"damaged ({exc})"
    except (OSError, ValueError, EOFError, KeyError, AttributeError) as exc:  # a bare .npy has no .files
        return None, f"unreadable ({type(exc).__name__}: {exc})"
    seal = arrays.pop("checksum", None)
    if seal is None and unsealed_ok:
        return arrays, None
    if seal is None or str(seal) != array_checksum(arrays):
        return None, "checksum missing or differs (a damaged or foreign file)"
    return arrays, None


def json_seal(doc: dict) -> str:
    """SHA-256 over a JSON document's content (its ``sha256`` entry left out; key order and layout do
    not count): the seal of a cached JSON record."""
    body = {k: v for k, v in doc.items() if k != "sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def sealed_json_text(doc: dict, **dump) -> str:
    """``doc`` as JSON text with its seal (:func:`json_seal`) as entry ``sha256``."""
    return json.dumps({**doc, "sha256": json_seal(doc)}, **dump) + "\n"


def read_sealed_json(path, unsealed_ok: bool = False) -> tuple[dict | None, str | None]:
    """The document of a file written with :func:`sealed_json_text` (seal removed) and None, or None
    and what is wrong with it: missing, unreadable, not a JSON object, or a seal that does not match
    (a flipped digit is valid JSON).  ``unsealed_ok``: an object from before the seal is accepted."""
    try:
        doc = json.loads(Path(path).read_text())
    except FileNotFoundError:
        return None, "missing"
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return None, f"unreadable ({type(exc).__name__})"
    if not isinstance(doc, dict):
        return None, "not a JSON object"
    if "sha256" not in doc and unsealed_ok:
        return doc, None
    if doc.get("sha256") != json_seal(doc):
        return None, "SHA-256 missing or differs (a damaged or foreign file)"
    return {k: v for k, v in doc.items() if k != "sha256"}, None


# -- reading ------------------------------------------------------------------------------------
def _read_problem(exc: OSError) -> str:
    if isinstance(exc, FileNotFoundError):
        return "does not exist"
    if isinstance(exc, IsADirectoryError):
        return "is a folder, not a file"
    return f"cannot be read ({exc.strerror or exc})"


def read_bytes(path, what: str = "file") -> bytes:
    """The bytes of ``path``; a missing, unreadable or folder path is a one-line error naming it."""
    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise HydrotheoryError(f"{what} {str(path)!r} {_read_problem(exc)}") from None


def read_text(path, what: str = "file") -> str:
    """UTF-8 text of ``path`` (binary content is refused with one line)."""
    data = read_bytes(path, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise HydrotheoryError(f"{what} {str(path)!r} is not UTF-8 text (byte {exc.start})") from None


# -- output locations, checked before any work -------------------------------------------------
def _writable_folder(folder: Path) -> bool:
    return folder.is_dir() and os.access(folder, os.W_OK | os.X_OK)


def check_output_file(path, what: str, *, parents: bool = True) -> None:
    """Refuse an output file that cannot be written: a folder, a read-only parent folder, or (only
    with ``parents=False``) a missing one.  Missing parents are created by the writers (every
    command's outputs go through :func:`atomic_write_bytes`), so a refused command creates nothing."""
    p = Path(os.path.abspath(path))
    if p.is_dir():
        raise HydrotheoryError(f"{what} {str(path)!r} is a folder; give a file name")
    if parents:
        check_output_dir(p.parent, f"{what} {str(path)!r}: folder", parents=True)
        return
    if not p.parent.is_dir():
        raise HydrotheoryError(f"{what} {str(path)!r}: folder {str(p.parent)!r} does not exist")
    if not _writable_folder(p.parent):
        raise HydrotheoryError(f"{what} {str(path)!r}: folder {str(p.parent)!r} is not writable")


def check_output_dir(path, what: str, *, parents: bool = True) -> None:
    """Refuse an output folder that cannot be created or written; missing parents are allowed
    (created with the folder) unless ``parents=False``."""
    p = Path(os.path.abspath(path))
    if p.exists():
        if not p.is_dir():
            raise HydrotheoryError(f"{what} {str(path)!r} exists and is not a folder")
        if not _writable_folder(p):
            raise HydrotheoryError(f"{what} {str(path)!r} is not writable")
        return
    probe = p.parent
    if not parents and not probe.exists():
        raise HydrotheoryError(f"{what} {str(path)!r}: parent folder {str(probe)!r} does not exist")
    while not probe.exists():
        probe = probe.parent
    if not _writable_folder(probe):
        raise HydrotheoryError(f"{what} {str(path)!r} cannot be created: {str(probe)!r} is not a writable folder")


# -- leftovers and folder swaps ----------------------------------------------------------------
def process_alive(pid: int) -> bool:
    """Whether process ``pid`` still runs (a writer whose temporary files must be left alone)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    # A zombie answers kill(pid, 0) but writes nothing: a killed worker stays one where no one reaps
    # it (a container whose init does not), and its temporaries are as stale as a dead writer's.
    with contextlib.suppress(OSError, IndexError):
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    return True


def remove_stale_temps(folder, recursive: bool = False) -> int:
    """Delete the temporary files of writers that died (kill -9, power loss); returns how many."""
    folder = Path(folder)
    if not folder.is_dir():
        return 0
    n = 0
    for p in (folder.rglob(f".*{TMP_SUFFIX}") if recursive else folder.glob(f".*{TMP_SUFFIX}")):
        m = _TMP_NAME.match(p.name)
        if p.is_file() and not (m and process_alive(int(m.group(1)))):
            with contextlib.suppress(OSError):
                p.unlink()
                n += 1
    return n


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: str, b: str) -> bool:
    """Swap two paths in one step (Linux renameat2); False where the system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), a)


def swap_dirs(new, old) -> None:
    """Put folder ``new`` in place of ``old`` (which may be missing) and delete the old content.

    Where the system allows, the two folders are exchanged in one step, so a
    reader (or a kill) sees the old set or the new set; elsewhere there is a
    moment without ``old``, and the old set is kept next to it until the end.
    """
    new, old = Path(new), Path(old)
    try:
        if not old.exists():
            os.replace(new, old)
            return
        if _exchange(str(new), str(old)):
            shutil.rmtree(new, ignore_errors=True)
            return
        aside = old.with_name(f".{old.name}.replaced-{os.getpid()}")
        os.replace(old, aside)
        os.replace(new, old)
        shutil.rmtree(aside, ignore_errors=True)
    except OSError as exc:
        raise _storage_error(old, exc) from None


def staging_dir(out) -> Path:
    """Where a forced replacement of folder ``out`` is computed until it is complete (then
    :func:`swap_dirs` puts it in place): the old results stay readable until then."""
    out = Path(os.path.abspath(out))
    return out.with_name(f".{out.name}.replacing")


def differences(there: dict, here: dict, prefix: str = "") -> list[str]:
    """What differs between two plans stored as plain data, key by key: ``"key (A there, B here)"``
    (nested dicts by ``prefix.key``); the words of a refusal to replace finished work."""
    out = []
    for k in sorted(there.keys() | here.keys(), key=str):
        a, b = there.get(k), here.get(k)
        if isinstance(a, dict) and isinstance(b, dict):
            out += differences(a, b, f"{prefix}{k}.")
        elif a != b:
            out.append(f"{prefix}{k} ({a!r} there, {b!r} here)")
    return out


def link_tree(src, dst) -> None:
    """Copy folder ``src`` into ``dst`` by hard links (copies where links fail), keeping files that
    ``dst`` already has: the reusable work of an old folder seeds its forced replacement."""
    src, dst = Path(src), Path(dst)
    try:
        for p in src.rglob("*"):
            target = dst / p.relative_to(src)
            if p.is_dir() and not p.is_symlink():
                target.mkdir(parents=True, exist_ok=True)
            elif p.is_file() and not target.exists() and not p.name.endswith(TMP_SUFFIX):
                target.parent.mkdir(parents=True, exist_ok=True)
                try:
                    os.link(p, target)
                except OSError:
                    shutil.copy2(p, target)
    except OSError as exc:
        raise _storage_error(dst, exc) from None
