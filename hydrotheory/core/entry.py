"""One behaviour at every entry point: what the ``hydrotheory`` command does with a usage mistake,
an error a user or the machine can cause, and Ctrl-C, for any program (the command line and the
module entry points such as ``python -m hydrotheory.reproduce.schemes``).

* A usage mistake is one line ``PROG: error: ... (see PROG --help)``, exit 2 (:class:`OneLineParser`).
* :func:`guarded` runs the work and maps what it raises: :class:`StorageError` and any
  ``OSError`` no check foresaw (exit 1), :class:`HydrotheoryError` (exit 2), a text file that is not
  UTF-8 (2), ``MemoryError`` (1), each one line ``PROG: error: ...`` with no traceback.
* Ctrl-C prints ``PROG: interrupted`` and exits 130; as the program's own entry point it leaves
  at once (``os._exit``), so that no library's clean-up hook (a half-started cluster, a pool) can
  print more.
* One writer per output location (:func:`output_lock`): a second program given the same ``--out``
  while the first writes is refused in one line.

Standard library only: the command line imports it before any work.
"""
from __future__ import annotations

import argparse
import contextlib
import fcntl
import hashlib
import os
import signal
import sys
import tempfile
from pathlib import Path

from hydrotheory.core.errors import HydrotheoryError, StorageError

__all__ = ["OneLineParser", "fail", "interrupted", "guarded", "quiet_interrupts_while_importing",
           "quiet_resource_tracker", "output_lock"]

_TRACKER_NOTE = "ignore:resource_tracker:UserWarning"


class OneLineParser(argparse.ArgumentParser):
    """Usage mistakes, too, are one line (with where to look), not argparse's usage block."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def fail(prog: str, message: str, status: int) -> int:
    print(f"{prog}: error: {message}", file=sys.stderr, flush=True)
    return status


def interrupted(prog: str, entry: bool) -> int:
    """One line for Ctrl-C (the work has stopped its workers); as the entry point, leave at once.
    Called in-process (``entry`` False: tests, a notebook), the caller's SIGINT handling is left as
    it was: ignoring it here would be inherited by every process the caller starts later."""
    if entry:
        signal.signal(signal.SIGINT, signal.SIG_IGN)   # a second Ctrl-C must not interrupt the clean-up
    print(f"{prog}: interrupted", file=sys.stderr, flush=True)
    if entry:
        sys.stdout.flush()
        os._exit(130)
    return 130


def quiet_interrupts_while_importing(prog: str) -> None:
    """For a module run as a program (``python -m ...``), called before its heavy imports: Ctrl-C
    during them is one line and exit 130, not a traceback from inside an import.  :func:`guarded`
    gives Ctrl-C back to Python (``KeyboardInterrupt``) when the work starts."""

    def leave(signum, frame):
        interrupted(prog, True)

    signal.signal(signal.SIGINT, leave)


def quiet_resource_tracker() -> None:
    """Workers stopped on Ctrl-C leave semaphores that multiprocessing's resource tracker (a helper
    process taking its warning filters from ours) reports at exit: noise after a deliberate stop."""
    if _TRACKER_NOTE not in sys.warnoptions:
        sys.warnoptions.append(_TRACKER_NOTE)


def guarded(prog: str, work, entry: bool) -> int:
    """``work()``'s exit status, every failure it can meet mapped to one line and a status."""
    if entry and signal.getsignal(signal.SIGINT) not in (signal.SIG_IGN, signal.default_int_handler):
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return int(work() or 0)
    except StorageError as exc:
        return fail(prog, str(exc), 1)
    except HydrotheoryError as exc:
        return fail(prog, str(exc), 2)
    except KeyboardInterrupt:
        return interrupted(prog, entry)
    except OSError as exc:  # a file-system fault no check foresaw: still one line naming the file
        where = f"{exc.filename}: " if exc.filename else ""
        return fail(prog, f"{where}{exc.strerror or exc}", 1)
    except UnicodeDecodeError as exc:
        return fail(prog, f"cannot decode a file as UTF-8 text ({exc.reason} at byte {exc.start})", 2)
    except MemoryError as exc:  # a size no check bounded: say so rather than dump the allocation
        return fail(prog, f"not enough memory for this request ({exc or 'MemoryError'})", 1)


# -- one writer per output location ------------------------------------------------------------
def _lock_file(path) -> Path:
    """The lock of output location ``path``: a file named by its resolved path in a private folder
    of the temporary directory, so that nothing is written next to the output before the work
    starts and a location that does not exist yet can be locked too."""
    key = hashlib.sha256(os.path.realpath(path).encode()).hexdigest()[:32]
    folder = Path(tempfile.gettempdir()) / f"hydrotheory-locks-{os.getuid()}"
    folder.mkdir(mode=0o700, exist_ok=True)
    return folder / f"{key}.lock"


@contextlib.contextmanager
def output_lock(path, what: str = "--out"):
    """Hold the one writer's lock of output location ``path`` (a file or folder) for the ``with``
    block; a second process asking for it is refused in one line naming the holder.

    ``flock`` is released by the system when its holder dies (kill -9 included), so no stale lock
    survives a crash; the lock files themselves are kept (removing one would let two writers
    lock two different files of one path)."""
    try:
        fd = os.open(_lock_file(path), os.O_RDWR | os.O_CREAT, 0o600)
    except OSError as exc:
        raise StorageError(f"cannot create the lock of {what} {str(path)!r} ({exc.strerror or exc})", exc.errno) from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "?"
            raise HydrotheoryError(f"{what} {str(path)!r} is being written by another process (pid {holder}); "
                                   "wait for it to finish, or choose another location") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)
