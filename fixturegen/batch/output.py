"""The output folder: only the driver writes into it, and it guards it.

Checked writable before any part runs, locked for the whole run (a second run
on it stops at once), swept of a killed run's temporary files, and a failed
part's outputs of an earlier run removed so nothing stale looks finished.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path

from ..errors import SetupError
from ..plugins import RECORD
from .jobs import Job


def sweep_temporaries(output: Path) -> None:
    """Remove temporary files a killed run left behind (atomic.py's naming); only
    called while holding the output folder's lock, so no live run owns them."""
    if not output.is_dir():
        return
    for tmp in output.glob(".*.tmp"):
        try:
            tmp.unlink()
        except OSError:
            pass


@contextlib.contextmanager
def output_lock(output: Path):
    """Hold an exclusive lock on the output folder for the whole run (flock on the
    folder itself: nothing to leave behind when a run is killed), so a second
    run on it stops at once with a clear message instead of sweeping the first
    one's temporary files."""
    try:
        import fcntl
    except ImportError:  # no flock: runs are not protected from each other
        yield
        return
    try:
        fd = os.open(output, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError as exc:
        raise SetupError(f"{output}: cannot open the output folder ({exc.strerror})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise SetupError(f"{output}: the output folder is in use by another run; wait "
                             "for it to end or choose another output") from None
        yield
    finally:
        os.close(fd)


def check_output_folder(output: Path) -> None:
    """Make sure outputs can be written into ``output`` (creating it), before any
    part runs: a file, a read-only or unreachable folder is a :class:`SetupError`."""
    if output.exists() and not output.is_dir():
        raise SetupError(f"{output}: is a file, not a folder (choose another output "
                         "folder)")
    try:
        output.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".fixturegen-probe-", dir=output)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        what = "is not a folder" if isinstance(exc, (NotADirectoryError, FileExistsError)) \
            else "cannot write into it"
        raise SetupError(f"{output}: {what} ({exc.strerror or type(exc).__name__})"
                         ) from None


def remove_stale(output: Path, job: Job, suffixes: dict[str, str]) -> None:
    """A part that failed keeps no outputs of an earlier run: its record first
    (so nothing looks finished), then the others. Other files are left alone."""
    names = [job.stem + s for k, s in suffixes.items() if k == RECORD and s]
    names += [job.stem + s for k, s in suffixes.items() if k != RECORD and s]
    for name in names:
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (output / name).unlink()


def remove_stale_sheet_parts(output: Path, job: Job, suffixes: dict[str, str],
                             count: int) -> None:
    """A sheet (``parts: each``) keeps no outputs of an earlier run's parts past
    its ``count`` parts (all of them when it failed as a whole): a drawing that
    lost a part, or no longer reads, leaves no ``{stem}-{k}.*`` that looks
    finished. Only parts whose record says it is part k of a sheet are
    removed (the file names alone may be another run's)."""
    record_suffix = suffixes.get(RECORD)
    if not record_suffix or not output.is_dir():
        return
    head = job.stem + "-"
    for entry in output.iterdir():
        name = entry.name
        k = name[len(head):-len(record_suffix)]
        if not (name.startswith(head) and name.endswith(record_suffix) and k.isdigit()
                and k.isascii() and int(k) > count):
            continue
        try:
            doc = json.loads(entry.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(doc, dict) and doc.get("part") == int(k):
            remove_stale(output, job.sheet_part(int(k)), suffixes)



class OutputWriteError(OSError):
    """An output could not be written (disk full, a name the file system
    refuses); ``name`` is the file. Nothing of the part was left half-done."""

    def __init__(self, name: str, exc: OSError) -> None:
        super().__init__(exc.errno, exc.strerror or type(exc).__name__)
        self.name = name


def write_outputs(folder: Path, files) -> None:
    """Write every ``(name, bytes)`` of one part, all or none: each into a
    temporary file beside its target first, then each renamed into place in
    order (the record, last, says the part is finished). When any write
    fails, the temporary files and the outputs already renamed are removed,
    and :class:`OutputWriteError` names the file."""
    from ..atomic import _new_temp

    temps: list[tuple[Path, Path]] = []
    name = ""
    try:
        for name, content in files:
            tmp = _new_temp(folder, name)
            temps.append((tmp, folder / name))
            _write_fully(tmp, content)
        placed: list[Path] = []
        try:
            for tmp, target in temps:
                name = target.name
                os.replace(tmp, target)
                placed.append(target)
        except OSError:
            for target in reversed(placed):  # the record, if placed, goes first
                with contextlib.suppress(OSError):
                    target.unlink()
            raise
    except OSError as exc:
        for tmp, _ in temps:
            with contextlib.suppress(OSError):
                tmp.unlink()
        raise OutputWriteError(name, exc) from None


def _write_fully(path: Path, content: bytes) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0))
    try:
        view = memoryview(content)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    finally:
        os.close(fd)


def remove_unwritten(output: Path, job: Job, written: dict[str, str]) -> None:
    """A finished part keeps no outputs of an earlier run in formats this run
    does not write (``report.formats`` shrank): the built-in reporters' files
    ``{stem}{suffix}`` that are not among ``written`` are removed, when they
    carry fixturegen's mark (every built-in report names fixturegen): a
    user's file of the same name is left alone."""
    from ..plugins import BUILTIN_SUFFIXES, part_formats

    kept = set(written.values())  # and what the part's fixture brings along (grid files)
    kept |= {BUILTIN_SUFFIXES[f] for f in part_formats((), job.settings.fixture)}
    for suffix in BUILTIN_SUFFIXES.values():
        path = output / (job.stem + suffix)
        if suffix in kept or not _ours(path):
            continue
        with contextlib.suppress(OSError):
            path.unlink()


def _ours(path: Path) -> bool:
    """Is ``path`` a regular file that a fixturegen reporter wrote?"""
    try:
        if not path.is_file() or path.is_symlink() or path.stat().st_size > 500_000_000:
            return False
        data = path.read_bytes()
        return b"fixturegen" in data or b"input_sha256" in data
    except OSError:
        return False
