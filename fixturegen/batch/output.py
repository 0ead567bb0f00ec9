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
    """A part that failed keeps no outputs of an earlier run: result.json first
    (so nothing looks finished), then the others. Other files are left alone."""
    names = [job.stem + s for k, s in suffixes.items() if k == "json" and s]
    names += [job.stem + s for k, s in suffixes.items() if k != "json" and s]
    for name in names:
        with contextlib.suppress(FileNotFoundError, IsADirectoryError):
            (output / name).unlink()


def remove_stale_sheet_parts(output: Path, job: Job, suffixes: dict[str, str],
                             count: int) -> None:
    """A sheet (``parts: each``) keeps no outputs of an earlier run's parts past
    its ``count`` parts (all of them when it failed as a whole): a drawing that
    lost a part, or no longer reads, leaves no ``{stem}-{k}.*`` that looks
    finished. Only parts whose ``result.json`` says it is part k of a sheet
    are removed (the file names alone may be another run's)."""
    json_suffix = suffixes.get("json")
    if not json_suffix or not output.is_dir():
        return
    head = job.stem + "-"
    for entry in output.iterdir():
        name = entry.name
        k = name[len(head):-len(json_suffix)]
        if not (name.startswith(head) and name.endswith(json_suffix) and k.isdigit()
                and k.isascii() and int(k) > count):
            continue
        try:
            doc = json.loads(entry.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        if isinstance(doc, dict) and doc.get("part") == int(k):
            remove_stale(output, job.sheet_part(int(k)), suffixes)

