"""What a run is made of: one job per input, what a worker sends back for it.

Jobs carry everything a worker needs (settings, formats, the drawing's bytes),
so a worker in another process or on another machine looks nothing up.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .. import __version__
from ..config.inputs import display_path, printable
from ..config.settings import PartSettings, settings_hash
from ..errors import ConfigError, LimitExceeded
from ..limits import budget_fits, finish_room
from ..options import Parts, Strategy

if TYPE_CHECKING:
    from ..config import RunConfig


@dataclass(frozen=True)
class Job:
    """One part to process: everything a worker needs, nothing it must look up.

    ``data`` is the drawing's bytes (filled in just before dispatch, so a
    long run does not hold every drawing in memory).
    """

    index: int
    source: str  # as shown to the user: relative to the config's folder
    path: str  # absolute path of the drawing
    stem: str  # output name stem, e.g. "pliers"
    settings: PartSettings
    formats: tuple[str, ...]
    config_hash: str
    want_result: bool = False
    data: bytes | None = None
    scratch: str | None = None  # private folder of this part, owned (and removed) by the run
    #: One part of a sheet (``parts: each``), run as a job of its own: ``piece``
    #: is the imported part (or, from an importer that reports a failed group
    #: apart, the ImportFailure of that group), ``part`` its k of ``{stem}-{k}``
    #: and ``sheet_parts`` how many parts the sheet has.
    piece: Any = None
    part: int | None = None
    sheet_parts: int | None = None
    #: The part's time limit in seconds (None: none), which the executor
    #: enforces; the grid search stops early enough to leave the reports room.
    timeout: float | None = None

    def sheet_part(self, k: int) -> Job:
        """The job of part ``k`` of a sheet (``parts: each``): outputs ``{stem}-{k}.*``."""
        return dataclasses.replace(self, stem=f"{self.stem}-{k}")

    @property
    def is_sheet(self) -> bool:
        """A sheet to split into its parts (not yet one of its parts)."""
        return self.settings.import_settings.parts == Parts.EACH and self.part is None


@dataclass(frozen=True)
class Outcome:
    """What a worker sends back for one part.

    ``files``: (file name, bytes) per reporter but the record's.
    ``record``: the part's record (:data:`fixturegen.plugins.RECORD`'s file, with
    the resume keys), written after ``files``; None when the run writes none.
    ``kind``: why a part failed (docs/result-json.md lists every ``error_kind``).
    """

    index: int
    ok: bool
    seconds: float
    error: str | None = None
    kind: str | None = None
    files: tuple[tuple[str, bytes], ...] = ()
    record: tuple[str, bytes] | None = None
    links: int | None = None
    quality_initial: float | None = None
    quality: float | None = None
    input_sha256: str = ""
    result: Any = None  # the Result object, for summary thumbnails
    trace: str | None = None
    clamp: str | None = None  # the clamp locator and its preload (N), docs/plate.md
    preload: float | None = None
    part: int | None = None  # k of ``{stem}-{k}`` for one part of a sheet (parts: each)
    buildable: bool | None = None  # the design meets the process (docs/plate.md)
    not_buildable: tuple[str, ...] = ()  # why not: rule and contact per reason
    facts: dict[str, Any] | None = None  # what the summaries show (summary.part_facts)
    #: A sheet read with ``parts: each``: its parts, (k, imported part or a
    #: :class:`FailedPiece`), each then run as a job of its own
    #: (:func:`pieces_of`), so each has its own timeout, outputs and failure.
    pieces: tuple[tuple[int, Any], ...] = ()

    @property
    def outputs(self) -> tuple[tuple[str, bytes], ...]:
        """Every file of the part in the order it is written: the record last."""
        return self.files + (() if self.record is None else (self.record,))

    @property
    def is_split(self) -> bool:
        return self.ok and bool(self.pieces)


@dataclass(frozen=True)
class FailedPiece:
    """A group of a sheet that could not be read (an open outline, a crossing):
    it fails as its own part while the sheet's other parts are solved."""

    kind: str
    message: str


Work = Callable[[Job], Outcome]
#: Called once per outcome; may return more jobs to run (the parts of a sheet).
Done = Callable[[Outcome], "Sequence[Job] | None"]


def pieces_of(job: Job, out: Outcome) -> list[Job]:
    """The jobs of a sheet's parts, from the outcome that split it; they share
    the sheet's drawing bytes (the parts were read from exactly those)."""
    count = len(out.pieces)
    return [dataclasses.replace(job.sheet_part(k), piece=piece, part=k, sheet_parts=count,
                                scratch=f"{job.scratch}-{k}" if job.scratch else None)
            for k, piece in out.pieces]


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def failed(job: Job, kind: str, message: str, seconds: float) -> Outcome:
    return Outcome(index=job.index, ok=False, seconds=seconds, error=message, kind=kind,
                   part=job.part)


def unreadable(exc: OSError) -> str:
    return f"cannot read the drawing: {exc.strerror or type(exc).__name__}"


def read_drawing(path: str | os.PathLike) -> bytes:
    """The drawing's bytes; a file past ``limits.MAX_DRAWING_BYTES`` is refused
    before it is read (OSError when it cannot be read at all)."""
    from .. import limits

    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        if size > limits.MAX_DRAWING_BYTES:
            raise LimitExceeded(f"the drawing is {size / 1e6:.3g} MB, more than "
                                f"{limits.MAX_DRAWING_BYTES / 1e6:g} MB (limit "
                                "MAX_DRAWING_BYTES)")
        return fh.read(limits.MAX_DRAWING_BYTES + 1)


def with_data(job: Job, done: Done) -> Job | None:
    """The job with its drawing's bytes; None (the part recorded as failed) when the
    drawing cannot be read any more (unreadable, vanished, a folder now). A part
    of a sheet keeps the bytes its sheet was split from."""
    if job.data is not None:
        return job
    try:
        return dataclasses.replace(job, data=read_drawing(job.path))
    except OSError as exc:
        done(failed(job, "input", unreadable(exc), 0.0))
        return None
    except LimitExceeded as exc:
        done(failed(job, "import", exc.detail, 0.0))
        return None


def plan(config: RunConfig) -> list[Job]:
    """One job per input, in sorted input order; output names checked for clashes."""
    from ..config.schema import plain_name

    jobs: list[Job] = []
    seen: dict[str, str] = {}
    sheets: dict[str, str] = {}
    for i, path in enumerate(config.inputs):
        source = printable(display_path(path, config.base_dir))
        stem = config.naming.format(stem=path.stem, name=path.name, parent=path.parent.name)
        try:
            plain_name(stem)
        except ValueError as exc:
            raise ConfigError(f"{config.path or 'config'}: naming: for input {source} it "
                              f"{exc}") from None
        if stem.lower() in seen:
            raise ConfigError(f"{config.path or 'config'}: inputs {seen[stem.lower()]} and "
                              f"{source} would both write {stem}.* into the output folder "
                              "(set naming: \"{parent}_{stem}\")")
        seen[stem.lower()] = source
        settings = config.settings_for(path)
        budget = settings.solve_options.budget_s
        if budget is not None and settings.solve_options.strategy == Strategy.PAPER:
            raise ConfigError(f"{config.path or 'config'}: solver.budget_s is given for "
                              f"{source}, whose strategy is paper (Algorithm 1, run once): "
                              "the budget would be ignored; remove it or use strategy: default")
        if not budget_fits(budget, config.timeout):
            assert config.timeout is not None and budget is not None
            raise ConfigError(f"{config.path or 'config'}: solver.budget_s of {budget:g} s for "
                              f"{source} does not fit the timeout of {config.timeout:g} s: "
                              f"the finish and the reports need {finish_room(config.timeout):g} "
                              "s after the search (make budget_s smaller or timeout larger)")
        if settings.import_settings.parts == Parts.EACH:
            sheets[stem.lower()] = source  # writes {stem}-1.*, {stem}-2.*, ...
        jobs.append(Job(index=i, source=source, path=str(path), stem=stem, settings=settings,
                        formats=config.formats,
                        config_hash=settings_hash(settings, config.formats, __version__),
                        want_result=config.summary_pdf and config.thumbnails,
                        timeout=config.timeout))
    for name, source in seen.items():  # a plain name that a sheet's part would take
        head, _, k = name.rpartition("-")
        if k.isdigit() and head in sheets and name not in sheets:
            raise ConfigError(f"{config.path or 'config'}: inputs {sheets[head]} (parts: each) "
                              f"and {source} could both write {name}.* into the output folder "
                              "(set naming: \"{parent}_{stem}\", or rename one)")
    return jobs
