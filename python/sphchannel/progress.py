"""What a run and a sweep show while they work: a bar on stderr when it is a
terminal (tqdm), else lines; the command line's only moving part."""

from __future__ import annotations

import os
import sys
import threading


def terminal_bar(total: int, initial: int = 0, **options):
    """A tqdm bar on stderr sized to the terminal, or None when stderr is no
    terminal (a log, a pipe)."""
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    # A terminal that reports no size (a bare pty) gets 80 x 24: tqdm hides
    # a bar below a screen of no lines.
    size = os.get_terminal_size(sys.stderr.fileno())
    return tqdm(total=total, initial=initial, file=sys.stderr, ncols=size.columns or 80,
                nrows=size.lines or 24, **options)


class RunProgress:
    """A run's bar over its steps, the lines of its output times on stdout
    and its warnings on stderr (warnings also with --quiet)."""

    def __init__(self, quiet: bool, n_steps: int, dt: float):
        self.quiet, self.n_steps, self.dt = quiet, n_steps, dt
        self.bar = None
        self.started = False

    def say(self, line: str) -> None:
        """An output time's line on stdout (above the bar; none with --quiet)."""
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.write(line, file=sys.stdout)
        else:
            print(line, flush=True)

    def warn(self, text: str) -> None:
        """A warning on stderr, --quiet or not."""
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            print(text, file=sys.stderr, flush=True)

    def update(self, step: int, n_steps: int, result) -> None:
        """The bar at this step (made at the first call, on a terminal)."""
        if not self.started and not self.quiet:
            self.started = True   # a restart's bar starts at its first step
            self.bar = terminal_bar(self.n_steps, result.start_step, unit=" steps", leave=False,
                                    bar_format="{percentage:3.0f}% |{bar}| {desc} "
                                               "[{elapsed} < {remaining}]")
        if self.bar is not None:
            self.bar.n = step
            self.bar.set_description_str(f"t = {step * self.dt:.5g} s", refresh=False)
            self.bar.refresh()

    def close(self) -> None:
        """Takes the bar off the terminal."""
        if self.bar is not None:
            self.bar.close()


class SweepProgress:
    """A sweep's bar over its points (failed and running as its postfix), else
    a line a point on stderr. Points finish on several threads at once."""

    def __init__(self, total: int, quiet: bool, swept_columns: list[str]):
        self.total, self.quiet, self.swept_columns = total, quiet, swept_columns
        self.done = self.failed = self.running = 0
        self.lock = threading.Lock()
        self.bar = None if quiet else terminal_bar(total, unit="point")

    def started(self) -> None:
        """A point began to run."""
        with self.lock:
            self.running += 1
            self._show()

    def finished(self, row: dict, reused: bool) -> None:
        """A point ended (reused: its files were there from before)."""
        with self.lock:
            self.running -= 0 if reused else 1
            self.done += 1
            self.failed += row["outcome"] == "failed"
            if self.bar is not None:
                self.bar.update(1)
                self._show()
            elif not self.quiet:
                swept = " ".join(f"{k}={row[k]}" for k in self.swept_columns if k in row)
                error = f"  L2 max {100 * row['l2_max']:.4f} %" if "l2_max" in row else ""
                note = " (done before)" if reused else ""
                print(f"[{self.done}/{self.total}] {row['id']} {swept}: {row['outcome']}"
                      f"{error}{note} {row['message']}".rstrip(), file=sys.stderr, flush=True)

    def _show(self) -> None:
        """The failed and running counts as the bar's postfix."""
        if self.bar is not None:
            self.bar.set_postfix_str(f"failed {self.failed}, running {self.running}")

    def close(self) -> None:
        """Takes the bar off the terminal."""
        if self.bar is not None:
            self.bar.close()
