"""Progress of a run as it goes: a tqdm bar on a terminal, one plain line per
part otherwise (logs, CI), so a long run shows where it is either way. Quiet
(``-q``) still prints the line of every part that failed."""

from __future__ import annotations

from typing import TextIO

from .summary import Row


def grid_text(row: Row) -> str:
    """``, grid Q1 x`` or ``, no grid fixture`` for a grid part (its reason is
    among the warnings of the summaries), else nothing."""
    if row.grid_q1 is not None:
        return f", grid Q1 {row.grid_q1:.4g}"
    return ", no grid fixture" if row.grid else ""


class Progress:
    """tqdm on a terminal, one plain line per part otherwise (logs, CI)."""

    def __init__(self, total: int, stream: TextIO, quiet: bool, verbose: bool) -> None:
        self.total, self.stream, self.quiet, self.verbose = total, stream, quiet, verbose
        self.count = 0
        self.bar = None
        if not quiet and total and getattr(stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=stream, unit="part", dynamic_ncols=True)

    def log(self, text: str) -> None:
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def part(self, row: Row, last: bool = True) -> None:
        """One row; the count is of drawings (``total``), so the rows of a sheet
        (``parts: each``) share its number and name their part, and ``last``
        says the drawing is done."""
        n = self.count + 1
        what = row.source if row.part is None else f"{row.source} part {row.part}"
        if row.status == "ok":
            text = (f"[{n}/{self.total}] ok     {what}  Q1 {row.quality:.4g}{grid_text(row)}"
                    f"  ({row.seconds:.2f} s{', resumed' if row.resumed else ''})")
        else:
            text = f"[{n}/{self.total}] FAILED {what}: {row.error}"
        if last:
            self.count = n
        if self.bar is not None:
            if row.status != "ok" or self.verbose:
                self.bar.write(text, file=self.stream)
            if last:
                self.bar.update(1)
        elif not self.quiet or row.status != "ok":  # -q: errors only, but every one
            print(text, file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

