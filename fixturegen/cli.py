"""The ``fixturegen`` command (docs/cli.md).

Exit status: 0 success; 1 a part could not be imported or solved (one line
naming the file and the reason); 2 bad usage or a bad config. Errors are one
line each; ``--debug`` adds the traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from .errors import ConfigError, FixturegenError, ImportFailure
from .limits import budget_fits, finish_room
from .run_templates import DEFAULT as DEFAULT_TEMPLATE

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


def _default_outputs() -> str:
    """The default outputs in words, from the reporter table (so help never drifts)."""
    from .plugins import BUILTIN_SUFFIXES, DEFAULT_FORMATS

    names = [f"PART{BUILTIN_SUFFIXES[f]}" for f in DEFAULT_FORMATS]
    return ", ".join(names[:-1]) + " and " + names[-1]

TEMPLATE = "production.yaml"


class _Usage(Exception):
    """Bad usage found after parsing (exit 2)."""


def _common() -> argparse.ArgumentParser:
    """Options accepted both before and after the subcommand."""
    p = argparse.ArgumentParser(add_help=False)
    g = p.add_argument_group("output")
    g.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                   help="print errors only")
    g.add_argument("-v", "--verbose", action="store_true", default=argparse.SUPPRESS,
                   help="print more (every part, also on a terminal)")
    g.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help="print the traceback of an error")
    return p


def _parser() -> argparse.ArgumentParser:
    from .options import EXECUTOR_KINDS as KINDS

    common = _common()
    p = argparse.ArgumentParser(
        prog="fixturegen", parents=[common],
        description="Design force-closure fixtures (locator pins) for hinged parts drawn "
                    "in DXF.",
        epilog="Exit status: 0 success, 1 a part could not be imported or solved, "
               "2 bad usage or config.")
    p.add_argument("--version", action="version", version=f"fixturegen {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    s = sub.add_parser("solve", parents=[common], help="solve one drawing",
                       description="Import one drawing, find its locators and write "
                                   f"{_default_outputs()} "
                                   "(report.formats of --config chooses).")
    s.add_argument("part", metavar="PART.dxf", type=Path)
    s.add_argument("--out", metavar="DIR", type=Path,
                   help="output folder (default: beside the drawing)")
    s.add_argument("--config", metavar="FILE.yaml", type=Path,
                   help="take import, solver and report settings from a run config "
                        "(its inputs are ignored)")
    s.add_argument("--seed", metavar="N", type=int, help="seed of the search")
    s.add_argument("--each", action="store_true",
                   help="every group of hinge-joined links is a part of its own "
                        "(parts: each): writes PART-1.*, PART-2.*, ...")
    s.add_argument("--timeout", metavar="SECONDS", type=float,
                   help="give up after this many seconds (default: the config's timeout, "
                        "else 300)")
    s.add_argument("--budget", metavar="SECONDS", type=float,
                   help="anytime search: best grasp found in this many seconds")
    s.add_argument("--strict", action="store_true",
                   help="exit 1 when the part has a warning or a plate that cannot be built "
                        "(strict: true in --config)")

    r = sub.add_parser("run", parents=[common], help="run a YAML-configured production batch",
                       description="Solve every input of a production config; write each "
                                   "part's outputs and summary.json/.csv/.pdf/.html.")
    r.add_argument("config", metavar="CONFIG.yaml", type=Path)
    r.add_argument("--resume", action="store_true",
                   help="skip parts whose drawing and settings match their existing result")
    r.add_argument("--workers", metavar="N", type=int, help="worker processes (default: "
                                                            "config, else CPU cores)")
    r.add_argument("--executor", choices=tuple(KINDS),
                   help="override the config's executor")
    r.add_argument("--strict", action="store_true",
                   help="exit 1 when any part has a warning or a plate that cannot be "
                        "built (strict: true in the config)")

    c = sub.add_parser("check", parents=[common], help="import only: links, hinges, problems",
                       description="Import a drawing and describe what was found, without "
                                   "solving.")
    c.add_argument("part", metavar="PART.dxf", type=Path)
    c.add_argument("--config", metavar="FILE.yaml", type=Path,
                   help="take the import settings from a run config")
    c.add_argument("--each", action="store_true",
                   help="list every part of a sheet (parts: each)")
    c.add_argument("--timeout", metavar="SECONDS", type=float,
                   help="give up after this many seconds (default: the config's timeout, "
                        "else 300)")

    i = sub.add_parser("init", parents=[common], help="write a commented production config",
                       description=f"Write DIR/{TEMPLATE} from a template (default: "
                                   f"{DEFAULT_TEMPLATE}, every option with its default "
                                   "and a comment).")
    i.add_argument("dir", metavar="DIR", nargs="?", type=Path, default=Path("."))
    i.add_argument("--template", metavar="NAME", default=DEFAULT_TEMPLATE,
                   help=f"the template to start from (default: {DEFAULT_TEMPLATE}; see --list)")
    i.add_argument("--list", action="store_true", help="list the templates and exit")
    i.add_argument("--force", action="store_true", help="overwrite an existing file")
    i.add_argument("--samples", action="store_true",
                   help="also copy the sample drawings into DIR, so 'fixturegen run' works at "
                        "once")
    return p


def _settings(config: Path | None, part: Path):
    """The part's settings from a config (with its overrides), or the defaults;
    the report formats; and the loaded config (None without one), whose
    timeout :func:`_time_limit` reads. The config is read once: a pipe
    (``--config <(...)``) cannot be read twice."""
    if config is None:
        from .config import DEFAULT_FORMATS, default_part_settings

        return default_part_settings(), DEFAULT_FORMATS, None
    from .config import load_config

    cfg = load_config(config, require_inputs=False)
    return cfg.settings_for(part), cfg.formats, cfg


def _each(settings, args):
    """``--each``: the drawing is a sheet of parts."""
    import dataclasses

    if not getattr(args, "each", False):
        return settings
    return dataclasses.replace(settings, import_settings=dataclasses.replace(
        settings.import_settings, parts="each"))


def _flag(options, flag: str, key: str, value):
    """``options`` with ``key`` set from ``--flag``, checked by the option's own
    declaration: the words of YAML and the API (``--seed: must be >= 0 (got
    -1)``, as ``solver.seed: must be >= 0 (got -1)`` in a config)."""
    try:
        return options.with_changes(**{key: value})
    except ConfigError as exc:
        detail = str(exc).split(f"{key}: ", 1)[-1]
        raise _Usage(f"--{flag}: {detail}") from None


def _run_flag(key: str, value):
    """A run key from ``--key``, checked by the run schema as in a config
    (``--timeout: must be > 0 (got -1)``, as ``timeout: must be > 0 (got -1)``)."""
    from .config.reading import run_value

    try:
        return run_value(key, value)
    except ConfigError as exc:
        raise _Usage(f"--{key}: {exc}") from None


def _time_limit(args, cfg) -> float | None:
    """Seconds ``solve``/``check`` may spend: --timeout, else the config's
    (``cfg``, the loaded config or None), else
    :data:`fixturegen.limits.PART_SECONDS` (0 or less, or past
    :data:`fixturegen.limits.MAX_TIMEOUT` but finite: bad usage, as in a config;
    the alarm clock cannot be set that far)."""

    from . import limits

    if args.timeout is not None:
        return _run_flag("timeout", args.timeout)
    if cfg is not None:
        return cfg.timeout
    return limits.PART_SECONDS


@contextlib.contextmanager
def _deadline(seconds: float | None, what: str):
    """Raise PartTimeout after ``seconds`` (SIGALRM: interrupts Python code)."""
    from .errors import PartTimeout

    if seconds is None or not hasattr(signal, "setitimer"):
        yield
        return

    def on_alarm(signum, frame):
        raise PartTimeout(f"timed out after {seconds:g} s")

    old = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _drawing_file(part: Path) -> None:
    """Bad usage unless ``part`` is a regular file: a folder or a device
    (/dev/zero reads forever) is named for what it is."""
    if part.is_file():
        return
    if part.is_dir():
        raise _Usage(f"{part}: is a folder, not a drawing")
    if part.exists():
        raise _Usage(f"{part}: not a regular file (a device, a pipe or a socket)")
    raise _Usage(f"{part}: no such file")


def _cmd_solve(args, out) -> int:
    import dataclasses

    from .batch import Job
    from .config import settings_hash

    part: Path = args.part
    _drawing_file(part)
    settings, formats, cfg = _settings(args.config, part)
    settings = _each(settings, args)
    for flag, key in (("seed", "seed"), ("budget", "budget_s")):
        if getattr(args, flag) is not None:
            settings = dataclasses.replace(settings, solve_options=_flag(
                settings.solve_options, flag, key, getattr(args, flag)))
    out_dir: Path = args.out if args.out is not None else part.parent
    from .batch import check_output_folder

    limit = _time_limit(args, cfg)
    budget = settings.solve_options.budget_s
    from .options import Strategy

    if budget is not None and settings.solve_options.strategy == Strategy.PAPER:
        raise _Usage(f"a search budget ({budget:g} s) does not apply to strategy: paper "
                     "(Algorithm 1, run once): remove it or use strategy: default")
    if not budget_fits(budget, limit):
        assert limit is not None and budget is not None
        raise _Usage(f"a search budget of {budget:g} s does not fit the time limit of "
                     f"{limit:g} s (--timeout): the finish and the reports need "
                     f"{finish_room(limit):g} s after the search")
    check_output_folder(out_dir)  # before spending minutes on the part

    job = Job(index=0, source=str(part), path=str(part.resolve()), stem=part.stem,
              settings=settings, formats=tuple(formats),
              config_hash=settings_hash(settings, formats, __version__), timeout=limit)
    from .batch import read_drawing

    try:
        data = read_drawing(part)
    except OSError as exc:
        raise _Usage(f"{part}: cannot read ({exc.strerror})") from None
    except ImportFailure as exc:
        raise ImportFailure(exc.detail, source=str(part)) from None
    strict = args.strict or bool(cfg is not None and cfg.strict)
    return _solve_parts(args, dataclasses.replace(job, data=data), limit, out_dir, out, strict)


def _solve_parts(args, job, limit: float | None, out_dir: Path, out, strict: bool) -> int:
    """Run the job (a sheet: each of its parts, each with the time limit) and
    write each part's outputs as it is done, all of a part's or none."""
    import dataclasses

    from ._text import plural
    from .batch import run_part
    from .batch.executors import EXECUTORS, Resources
    from .batch.jobs import pieces_of
    from .batch.output import OutputWriteError, remove_unwritten, write_outputs
    from .config import printable
    from .errors import PartTimeout
    from .plugins import output_suffixes

    part, status = printable(str(args.part)), EXIT_OK

    def done(sub):
        nonlocal status
        if sub.is_split:
            return pieces_of(job, sub)
        label = f"{part} part {sub.part}" if sub.part is not None else part
        if sub.ok:
            try:
                write_outputs(out_dir, sub.outputs)
                remove_unwritten(out_dir, job if sub.part is None else job.sheet_part(sub.part),
                                 output_suffixes(job.formats))
            except OutputWriteError as exc:
                where = printable(str(out_dir / exc.name))
                sub = dataclasses.replace(sub, ok=False, trace=None,
                                          error=f"{where}: cannot write ({exc.strerror})")
                label = ""
        if not sub.ok:
            if args.debug and sub.trace:
                print(sub.trace.rstrip(), file=sys.stderr)
            print(f"{label}: {printable(sub.error or '')}" if label else sub.error,
                  file=sys.stderr)
            status = EXIT_FAILED
        elif not args.quiet:
            files = ", ".join(printable(str(out_dir / n)) for n, _ in sub.outputs)
            print(f"{label}: Q1 {sub.quality:.4g} (initial {sub.quality_initial:.4g}), "
                  f"{plural(sub.links or 0, 'link')}{_grid_words(sub.facts)}; wrote {files}",
                  file=out)
        if sub.ok and sub.buildable is False:
            print(f"{label}: not buildable to the process: "
                  f"{printable('; '.join(sub.not_buildable))}", file=sys.stderr)
        if sub.ok and strict and (sub.buildable is False or (sub.facts or {}).get("warnings")):
            status = EXIT_FAILED  # it needs attention, and --strict makes that fail
        return None

    try:
        EXECUTORS["serial"]([job], run_part, limit, done, Resources())
    except PartTimeout as exc:  # the alarm rang just outside the part's own handler
        raise PartTimeout(f"{part}: {exc}") from None
    return status


def _grid_words(facts) -> str:
    """``, grid Q1 x`` or ``, no grid fixture: <reason>`` for a grid part."""
    from .config import printable

    facts = facts or {}
    if facts.get("grid_q1") is not None:
        return f", grid Q1 {facts['grid_q1']:.4g}"
    if facts.get("grid_reason") is not None:
        return f", no grid fixture: {printable(facts['grid_reason'])}"
    return ""


def _cmd_check(args, out) -> int:
    from .plugins import importer_for

    part_path: Path = args.part
    _drawing_file(part_path)
    settings, _, cfg = _settings(args.config, part_path)
    settings = _each(settings, args)
    limit = _time_limit(args, cfg)
    from . import limits

    size = part_path.stat().st_size
    if size > limits.MAX_DRAWING_BYTES:
        raise ImportFailure(f"the drawing is {size / 1e6:.3g} MB, more than "
                            f"{limits.MAX_DRAWING_BYTES / 1e6:g} MB (limit "
                            "MAX_DRAWING_BYTES)", source=str(part_path))
    imp = importer_for(part_path)
    from .errors import PartTimeout

    try:
        with _deadline(limit, str(part_path)):
            found = imp.load_parts_with_report(part_path, settings.import_settings)
    except ImportFailure as exc:
        # name the file as the user gave it, keeping the error's own class
        exc.source, exc.args = str(part_path), (f"{part_path}: {exc.detail}",)
        raise
    except PartTimeout as exc:
        raise PartTimeout(f"{part_path}: {exc}") from None
    from .importers.describe import describe_all

    print(_shown(describe_all(found, verbose=args.verbose)), file=out)
    return EXIT_OK


def _cmd_run(args, out) -> int:
    from .batch import run_batch
    from .config import load_config

    if args.workers is not None:
        _run_flag("workers", args.workers)
    config = load_config(args.config)
    if args.strict:
        import dataclasses

        config = dataclasses.replace(config, strict=True)

    def on_term(signum, frame):  # like Ctrl-C: stop the workers, remove the scratch
        raise KeyboardInterrupt

    main_thread = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGTERM, on_term) if main_thread else None
    try:
        report = run_batch(config, resume=True if args.resume else None,
                           workers=args.workers, executor=args.executor, quiet=args.quiet,
                           verbose=args.verbose, debug=args.debug)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, old)
    if not args.quiet or report.exit_status:
        print(report.final_line(), file=sys.stderr, flush=True)
    return report.exit_status


def template_text(name: str = DEFAULT_TEMPLATE) -> str:
    """The commented config that ``init --template NAME`` writes (templates/)."""
    from .run_templates import template

    return template(name).text


def _cmd_init(args, out) -> int:
    from .atomic import write_text
    from .run_templates import templates

    if args.list:
        for t in templates().values():
            print(f"{t.name:<10} {t.description}", file=out)
        return EXIT_OK
    text = template_text(args.template)
    if args.samples:
        from .run_templates import with_sample_overrides

        text = with_sample_overrides(text)
    if args.dir.exists() and not args.dir.is_dir():
        raise _Usage(f"{args.dir}: is a file, not a folder")
    target = args.dir / TEMPLATE
    if target.is_dir():
        raise _Usage(f"{target}: is a folder, not a file")
    if target.exists() and not args.force:
        raise _Usage(f"{target}: already exists (use --force to overwrite)")
    try:
        write_text(target, text)
        copied = _copy_samples(args.dir, args.force) if args.samples else []
    except OSError as exc:
        where = getattr(exc, "filename", None) or target
        raise _Usage(f"{where}: cannot write ({exc.strerror or type(exc).__name__})") from None
    if not args.quiet:
        if copied:
            n = len(copied)
            print(f"wrote {target} and {n} sample drawing{'' if n == 1 else 's'}; run: "
                  f"fixturegen run {target}", file=out)
        else:
            print(f"wrote {target}: edit 'inputs' and 'output', then run: fixturegen run "
                  f"{target}", file=out)
    return EXIT_OK


def _copy_samples(folder: Path, force: bool) -> list[Path]:
    """Copy the sample drawings into ``folder``; an existing file is kept unless
    ``force``. Returns the files written."""
    from .atomic import write_bytes
    from .run_templates import sample_folder

    src = sample_folder()
    written = []
    for f in sorted(src.iterdir(), key=lambda f: f.name):
        if not f.name.endswith(".dxf") or not f.is_file():
            continue
        target = folder / f.name
        if target.exists() and not force:
            continue
        write_bytes(target, f.read_bytes())
        written.append(target)
    return written


def _shown(text: str) -> str:
    """Text for the terminal, line by line: an ANSI escape or another control
    character from a drawing (a layer name) shows escaped instead of acting."""
    from .config.inputs import printable

    return "\n".join(printable(line) for line in text.split("\n"))


_COMMANDS = {"solve": _cmd_solve, "run": _cmd_run, "check": _cmd_check, "init": _cmd_init}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``fixturegen`` script; returns the exit status."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    for flag in ("quiet", "verbose", "debug"):
        if not hasattr(args, flag):
            setattr(args, flag, False)
    if not (args.debug or args.verbose):
        # numeric warnings (overflow in a hostile drawing, ...) would break the
        # one-line-per-problem promise; the error itself says what went wrong
        warnings.simplefilter("ignore")
    if args.command is None:
        parser.print_usage(sys.stderr)
        print("fixturegen: error: a command is required (solve, run, check, init)",
              file=sys.stderr)
        return EXIT_USAGE
    try:
        return _COMMANDS[args.command](args, sys.stdout)
    except KeyboardInterrupt:
        print("fixturegen: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("fixturegen: out of memory", file=sys.stderr)
        return EXIT_FAILED
    except (ConfigError, _Usage) as exc:
        if args.debug:
            traceback.print_exc()
        print(_shown(str(exc)), file=sys.stderr)
        return EXIT_USAGE
    except FixturegenError as exc:
        if args.debug:
            traceback.print_exc()
        print(_shown(str(exc).splitlines()[0]) if str(exc) else type(exc).__name__,
              file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:  # noqa: BLE001 - one line for people, traceback on request
        if args.debug:
            traceback.print_exc()
        print(f"fixturegen: internal error: {type(exc).__name__}: {exc}".splitlines()[0],
              file=sys.stderr)
        return EXIT_FAILED
