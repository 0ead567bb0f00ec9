"""The pipeline of one part (import -> solve -> plate -> reports), as bytes.

It runs wherever an executor puts it (this process, a worker process, a dask
task) and never touches the output folder: it reads the drawing's bytes from
the job, writes the reports into a private scratch folder and returns their
bytes. It never raises: the outcome says why a part failed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import shutil
import tempfile
import time
import traceback
from pathlib import Path

from .. import __version__
from ..config.inputs import printable
from ..errors import (
    ConfigError,
    FixturegenError,
    ImportFailure,
    LimitExceeded,
    PartTimeout,
    SolverError,
)
from ..options import Fixture
from .jobs import FailedPiece, Job, Outcome, failed, read_drawing, sha256, unreadable

#: Memory limit of this worker process in MB (set by the parent's executor), for messages.
_MEMORY_LIMIT_MB: int | None = None


def warm_up() -> None:
    """Import the heavy modules once per worker, before the first part."""
    from .. import solver  # noqa: F401
    from ..plugins import IMPORTERS, REPORTERS, load_group

    load_group(IMPORTERS)
    try:
        load_group(REPORTERS)
    except Exception:  # noqa: BLE001 - reported per part, with the part's name
        pass


def limit_memory(memory_mb: int | None) -> None:
    """Cap this process's address space (RLIMIT_AS), so a part that needs more gets
    a MemoryError (recorded as ``error_kind: memory``) instead of taking the host
    down; best effort where the platform has no such limit."""
    global _MEMORY_LIMIT_MB
    if not memory_mb:
        return
    try:
        import resource

        _soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        limit = memory_mb * 2 ** 20
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
        _MEMORY_LIMIT_MB = memory_mb
    except (ImportError, ValueError, OSError):
        pass


@contextlib.contextmanager
def part_scratch(job: Job):
    """The part's private scratch folder, removed when the part ends.

    It is ``job.scratch`` (inside a folder the run creates and removes, so the
    parent cleans up after a worker it killed) when that folder is reachable
    here, else a new temporary folder (a dask worker on another machine).
    """
    path: Path | None = None
    if job.scratch and Path(job.scratch).parent.is_dir():
        path = Path(job.scratch)
        path.mkdir(exist_ok=True)
    else:
        path = Path(tempfile.mkdtemp(prefix="fixturegen-"))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


def run_part(job: Job) -> Outcome:
    """Import, solve and report one part; never raises (the outcome says why).

    A sheet (``parts: each``) is only imported here: the outcome lists its parts
    (``pieces``), and each is then run as a job of its own (``job.piece``)."""
    t0 = time.perf_counter()
    try:
        data = job.data if job.data is not None else read_drawing(job.path)
    except OSError as exc:
        return failed(job, "input", unreadable(exc), time.perf_counter() - t0)
    except LimitExceeded as exc:
        return failed(job, "import", exc.detail, time.perf_counter() - t0)
    sha = sha256(data)
    try:
        with part_scratch(job) as scratch:
            out = _pipeline(job, data, sha, scratch, t0)
    except MemoryError:
        out = out_of_memory(job, time.perf_counter() - t0, sha)
    return dataclasses.replace(out, part=job.part) if job.part is not None else out


def out_of_memory(job: Job, seconds: float, sha: str = "") -> Outcome:
    limit = f" (worker limit {_MEMORY_LIMIT_MB} MB)" if _MEMORY_LIMIT_MB else ""
    return Outcome(index=job.index, ok=False, seconds=seconds, error=f"out of memory{limit}",
                   kind="memory", input_sha256=sha, part=job.part)


def _pipeline(job: Job, data: bytes, sha: str, scratch: Path, t0: float) -> Outcome:
    try:
        from ..importers import load_part

        # the reporters see the drawing's name as valid Unicode (undecodable bytes
        # as \xNN), so every report can show it
        src = scratch / printable(Path(job.path).name)
        src.write_bytes(data)
        if job.piece is not None:
            if isinstance(job.piece, FailedPiece):  # this group alone could not be read
                return failed(job, job.piece.kind, job.piece.message, 0.0)
            return _of_sheet(job, _solve_and_report(job, job.piece, src, scratch, sha, t0))
        if job.is_sheet:
            from ..importers import load_parts

            found = load_parts(src, job.settings.import_settings)
            pieces = tuple((getattr(p, "index", None) or k, _piece(p))
                           for k, p in enumerate(found, start=1))
            return Outcome(index=job.index, ok=True, seconds=time.perf_counter() - t0,
                           input_sha256=sha, pieces=pieces)
        part = load_part(src, job.settings.import_settings)
        return _solve_and_report(job, part, src, scratch, sha, t0)
    except MemoryError:
        raise
    except FixturegenError as exc:
        return _error(job, exc, sha, t0)
    except Exception as exc:  # noqa: BLE001 - one part's bug must not stop the run
        return _internal(job, exc, sha, t0)


def _piece(found):
    """A part of a sheet as its job carries it. The seam for per-group import
    failures: an importer's ``load_parts`` may list an ImportFailure in place
    of a group it could not read, and only that part fails."""
    if isinstance(found, FixturegenError):
        kind = "import" if isinstance(found, ImportFailure) else "error"
        detail = found.detail if isinstance(found, ImportFailure) else str(found)
        return FailedPiece(kind, detail.splitlines()[0] if detail else type(found).__name__)
    return found


def _internal(job: Job, exc: Exception, sha: str, t0: float) -> Outcome:
    return Outcome(index=job.index, ok=False, seconds=time.perf_counter() - t0,
                   error=f"internal error: {type(exc).__name__}: {exc}".splitlines()[0],
                   kind="internal", input_sha256=sha, trace=traceback.format_exc())


def _error(job: Job, exc: FixturegenError, sha: str, t0: float) -> Outcome:
    kind = ("import" if isinstance(exc, ImportFailure) else "timeout"
            if isinstance(exc, PartTimeout) else "solve" if isinstance(exc, SolverError)
            else "config" if isinstance(exc, ConfigError) else "error")
    message = exc.detail if isinstance(exc, ImportFailure) else str(exc)
    return Outcome(index=job.index, ok=False, seconds=time.perf_counter() - t0,
                   error=message.splitlines()[0] if message else type(exc).__name__,
                   kind=kind, input_sha256=sha)


def _check_links(job: Job, n_links: int) -> None:
    """Settings that can only be checked against the imported part."""
    allowed = job.settings.solve_options.allowed_links
    if allowed:
        missing = sorted({a for a in allowed if a > n_links})
        if missing:
            which = ", ".join(map(str, missing))
            raise ConfigError(f"solver.allowed_links: no link {which} (the part has "
                              f"{n_links} link{'s' if n_links != 1 else ''})")


def _of_sheet(job: Job, sub: Outcome) -> Outcome:
    """A sheet part's outcome, its record told how many parts the sheet has
    (``sheet_parts``): resume needs to know that all are done. Without a
    record there is nothing to tell."""
    if not sub.ok or sub.record is None:
        return sub
    name, content = sub.record
    return dataclasses.replace(
        sub, record=(name, _with_keys(content, sheet_parts=job.sheet_parts)))


def _stamp(doc_bytes: bytes, job: Job, sha: str, seconds: float) -> bytes:
    """Add the resume keys to the record's document."""
    return _with_keys(doc_bytes, input_sha256=sha, config_hash=job.config_hash,
                      part_seconds=round(seconds, 4))


def _with_keys(doc_bytes: bytes, **keys) -> bytes:
    """The record's JSON document with ``keys`` added, written as its reporter does."""
    doc = json.loads(doc_bytes)
    doc.update(keys)
    return (json.dumps(doc, indent=2) + "\n").encode("utf-8")


def _solve_and_report(job: Job, part, src: Path, scratch: Path, sha: str, t0: float
                      ) -> Outcome:
    """Solve one imported part and render its reports; never raises."""
    try:
        from ..plugins import RECORD, part_formats, reporters
        from ..reporters import ReportContext
        from ..solver import solve

        t_part = time.perf_counter()
        _check_links(job, part.n)
        st = job.settings
        result = solve(part, st.solve_options, st.plate)
        if st.fixture == Fixture.GRID:
            from ..grid import with_grid
            from ..grid.budget import grid_deadline

            # the part's time counts from t0 (the executor's clock starts then)
            result = with_grid(result, st.grid, deadline=grid_deadline(t0, job.timeout))
        ctx = ReportContext(source_path=src, config_hash=job.config_hash, version=__version__)
        files: list[tuple[str, bytes]] = []
        record: tuple[str, bytes] | None = None
        out_dir = scratch / "out"
        out_dir.mkdir(parents=True)
        for rep in reporters(part_formats(job.formats, st.fixture)):
            name = job.stem + rep.suffix
            rep.write(result, out_dir / name, ctx)
            content = (out_dir / name).read_bytes()
            if rep.name == RECORD:
                record = (name, content)
            else:
                files.append((name, content))
        seconds = time.perf_counter() - t_part if job.piece is not None else \
            time.perf_counter() - t0
        if record is not None:
            record = (record[0], _stamp(record[1], job, sha, seconds))
        # a grid part's clamp is the grid design's (its facts), not the drilled plate's
        clamp = result.plate.clamp if result.plate is not None and result.grid is None else None
        from .facts import part_facts

        facts = part_facts(json.loads(record[1]) if record is not None else result.to_json())
        return Outcome(index=job.index, ok=True, seconds=seconds, files=tuple(files),
                       record=record,
                       links=part.n, quality_initial=float(result.quality_initial),
                       quality=float(result.quality_final), input_sha256=sha,
                       result=result if job.want_result else None,
                       clamp=clamp.locator if clamp else None,
                       preload=round(clamp.preload, 6) if clamp else None, facts=facts,
                       buildable=None if result.buildable is None else result.buildable.ok,
                       not_buildable=() if result.buildable is None
                       else result.buildable.reasons)
    except MemoryError:
        raise
    except FixturegenError as exc:
        if isinstance(exc, PartTimeout):
            raise  # the part's time is up: the executor records it
        return _error(job, exc, sha, t0)
    except Exception as exc:  # noqa: BLE001 - one part's bug must not stop the run
        return _internal(job, exc, sha, t0)
