"""One progress line for a campaign whose runs go in worker processes.

Workers send their runs' lines through a queue (:class:`WorkerSay`); the campaign's process
counts the cases they finish against the cases it expects and keeps one line up to date:
tasks done of all, cases done of all, elapsed time and an ETA from the rate so far. On a
terminal the line is rewritten in place; elsewhere (CI, a log file) the workers' own lines go
through as they come, with the progress line at least every ``HEARTBEAT_S`` seconds, so the
job never goes quiet for long.
"""

from __future__ import annotations

import multiprocessing
import queue
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

from clayflow.protocols.runner import is_case_end, worker_process_init

#: the longest a non-terminal output stays quiet (s)
HEARTBEAT_S = 10.0


@dataclass(frozen=True)
class WorkerSay:
    """The progress callable of one task in a worker: each line goes to the campaign."""

    task: str
    lines: object  # a multiprocessing queue

    def __call__(self, line: str) -> None:
        self.lines.put((self.task, line))


class CampaignProgress:
    """Counts finished cases per task and writes the campaign's progress line."""

    def __init__(self, name: str, expected_cases: dict[str, int], stream=None):
        self.name = name
        self.expected = dict(expected_cases)
        self.done = {task: 0 for task in expected_cases}
        self.finished: set[str] = set()
        self.stream = stream or sys.stderr
        self.terminal = bool(getattr(self.stream, "isatty", lambda: False)())
        self.started = time.perf_counter()
        self.last = self.started
        self.shown = ""  # the progress line last written

    def line(self) -> str:
        """``[name] tasks a/b, cases c/d, 12 s, ETA 30 s``."""
        cases = sum(min(self.done[t], self.expected[t]) if t not in self.finished
                    else self.expected[t] for t in self.expected)
        total = sum(self.expected.values())
        elapsed = time.perf_counter() - self.started
        eta = (f", ETA {elapsed * (total - cases) / cases:.0f} s" if 0 < cases < total else "")
        return (f"[{self.name}] tasks {len(self.finished)}/{len(self.expected)}, cases "
                f"{cases}/{total}, {elapsed:.0f} s{eta}")

    def report(self, task: str, text: str) -> None:
        """One line from a worker's task."""
        if is_case_end(text):
            self.done[task] = self.done.get(task, 0) + 1
        if not self.terminal:
            print(f"[{task}] {text}", file=self.stream, flush=True)
        self.show()

    def task_done(self, task: str) -> None:
        self.finished.add(task)
        self.show(force=True)

    def show(self, force: bool = False) -> None:
        now = time.perf_counter()
        line = self.line()
        if self.terminal:
            print("\r" + line.ljust(78), end="", file=self.stream, flush=True)
        elif force or now - self.last >= HEARTBEAT_S:
            print(line, file=self.stream, flush=True)
        else:
            return
        self.last, self.shown = now, line

    def close(self) -> None:
        """End the progress line (on a terminal) or write it once more if it changed."""
        if self.terminal:
            print(file=self.stream, flush=True)
        elif self.line() != self.shown:
            print(self.line(), file=self.stream, flush=True)

    def follow(self, futures: dict, lines) -> dict:
        """Report the workers' lines until every future is done; their results by task."""
        pending = dict(futures)
        results = {}
        while pending:
            try:
                task, text = lines.get(timeout=1.0)
                self.report(task, text)
            except queue.Empty:
                self.show()
            for task in [t for t, f in pending.items() if f.done()]:
                results[task] = pending.pop(task).result()  # a failed task raises here
                self.task_done(task)
        while True:  # what the workers said last
            try:
                self.report(*lines.get_nowait())
            except queue.Empty:
                break
        self.close()
        return {task: results[task] for task in futures}


def run_in_workers(name: str, tasks: dict, expected_cases: dict[str, int], jobs: int) -> dict:
    """Run ``tasks`` (task -> (function, *args), each called as ``function(*args, say)``) in
    ``jobs`` spawned worker processes, submitted in the dict's order, with one progress line
    for them all (``expected_cases``: task -> cases its lines will report); results by task."""
    context = multiprocessing.get_context("spawn")
    progress = CampaignProgress(name, expected_cases)
    with context.Manager() as manager, ProcessPoolExecutor(
            max_workers=max(1, jobs), initializer=worker_process_init, mp_context=context) as pool:
        lines = manager.Queue()
        futures = {task: pool.submit(function, *args, WorkerSay(task, lines))
                   for task, (function, *args) in tasks.items()}
        return progress.follow(futures, lines)
