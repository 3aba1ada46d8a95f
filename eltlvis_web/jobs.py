"""The interface's background job runner: every browser event is handled off viser's event loop.

viser runs ``async`` callbacks in order on its event loop and plain ones in a thread pool, in
no order (docs/design/viser-notes.md). A plan that takes seconds on the event loop freezes every
browser; in the pool it holds the session's lock while the next clicks run in any order, and
lose. So the binding hands every event to :class:`Jobs`, which does them one at a time, in the
order they came, on its own thread: clicks are queued, never dropped, and never reordered.

Every job runs under a :func:`planner.budget.limits` block with a deadline of
:data:`JOB_SECONDS` and the job's cancel event. Long work (plan, robot run, automatic roadmap,
loading a map) is a *long* job: :meth:`Jobs.cancel` (the panel's Cancel button, which is
handled at once, not queued) stops it at the planner's next budget check. Listeners hear when a
long job starts and ends (the panel shows its progress); events that arrive meanwhile wait in
the queue.

A view of the latest state that can take long, such as drawing the formula's automaton, is
done *aside* (:meth:`Jobs.aside`): on a second thread, under the same deadline and cancel, so
no click waits behind it; a newer one replaces it (the one under way is cancelled).

>>> jobs = Jobs()
>>> seen = []
>>> for k in range(3):
...     _ = jobs.submit(f"job {k}", lambda k=k: seen.append(k))
>>> jobs.wait()
>>> seen
[0, 1, 2]
>>> jobs.close()
"""

from __future__ import annotations

import queue
import sys
import threading
from dataclasses import dataclass, field
from typing import Any, Callable

from planner.budget import limits
from planner.errors import PlannerError

JOB_SECONDS = 30.0
"""The deadline of a job (s): past it, the planner stops with a budget error."""


@dataclass
class Job:
    """One piece of work: its name, whether it is long, what to call when it fails, and its cancel event."""

    name: str
    work: Callable[[], Any]
    long: bool = False
    failed: Callable[[Exception], None] | None = None
    cancel: threading.Event = field(default_factory=threading.Event)


Listener = Callable[["Job | None"], None]
"""Called with the long job that starts, and with ``None`` when it ends."""


class Jobs:
    """A queue of jobs done one at a time on one thread, in the order they were submitted."""

    def __init__(self) -> None:
        self._queue: queue.Queue[Job | None] = queue.Queue()
        self._listeners: list[Listener] = []
        self.running: Job | None = None
        """The long job being done, if any."""
        self.running_aside: Job | None = None
        """The job being done aside, if any."""
        self._next_aside: Job | None = None
        self._aside_ready = threading.Condition()
        self._closed = False
        self._thread = threading.Thread(target=self._loop, name="eltlvis-jobs", daemon=True)
        self._thread.start()
        self._aside_thread = threading.Thread(target=self._aside_loop, name="eltlvis-aside", daemon=True)
        self._aside_thread.start()

    @property
    def busy(self) -> bool:
        """Whether a long job or a job aside is under way (the panel shows Cancel)."""
        return self.running is not None or self.running_aside is not None

    @property
    def queued(self) -> int:
        """How many jobs wait behind the current one."""
        return self._queue.qsize()

    def subscribe(self, listener: Listener) -> None:
        """Hear when a long job starts (``listener(job)``) and ends (``listener(None)``)."""
        self._listeners.append(listener)

    def submit(self, name: str, work: Callable[[], Any], long: bool = False,
               failed: Callable[[Exception], None] | None = None) -> Job:
        """Queue ``work()``. An exception it raises goes to ``failed`` (a ``PlannerError`` is
        expected there; anything else is also printed as one ``error:`` line on stderr)."""
        job = Job(name, work, long, failed)
        self._queue.put(job)
        return job

    def aside(self, name: str, work: Callable[[], Any], failed: Callable[[Exception], None] | None = None) -> Job:
        """Do ``work()`` on the second thread, beside the queue, as a long job (deadline and
        cancel). It replaces the job aside that waits, and the one under way is cancelled."""
        job = Job(name, work, True, failed)
        with self._aside_ready:
            if self.running_aside is not None:
                self.running_aside.cancel.set()
            self._next_aside = job
            self._aside_ready.notify()
        return job

    def cancel(self) -> bool:
        """Cancel the long job and the job aside being done; returns whether there was one."""
        jobs = [job for job in (self.running, self.running_aside) if job is not None]
        for job in jobs:
            job.cancel.set()
        return bool(jobs)

    def wait(self) -> None:
        """Return when every job submitted so far is done (for tests and replays)."""
        done = threading.Event()
        self._queue.put(Job("wait", done.set))
        done.wait()

    def close(self) -> None:
        """Stop after the jobs already queued (the one running and the job aside are cancelled)."""
        self.cancel()
        self._queue.put(None)
        with self._aside_ready:
            self._closed = True
            self._aside_ready.notify()
        self._thread.join(timeout=5)
        self._aside_thread.join(timeout=5)

    def _tell(self, job: Job | None) -> None:
        for listener in list(self._listeners):
            try:
                listener(job)
            except Exception as exc:  # a listener's failure must not stop the queue
                print(f"error: job listener: {type(exc).__name__}: {exc}", file=sys.stderr)

    def _loop(self) -> None:
        while True:
            job = self._queue.get()
            if job is None:
                return
            if job.long:
                self.running = job
                self._tell(job)
            try:
                self._do(job)
            finally:
                if job.long:
                    self.running = None
                    self._tell(None)

    def _aside_loop(self) -> None:
        while True:
            with self._aside_ready:
                while self._next_aside is None and not self._closed:
                    self._aside_ready.wait()
                if self._closed:
                    return
                job, self._next_aside = self._next_aside, None
                self.running_aside = job
            self._tell(job)
            try:
                self._do(job)
            finally:
                with self._aside_ready:
                    self.running_aside = None
                self._tell(None)

    def _do(self, job: Job) -> None:
        """Do one job under the deadline and its cancel event (a short one too: its edits, such
        as writing an LTLvis graph's formula, stop at the same budgets). Its failure goes to
        ``job.failed``, never further."""
        try:
            with limits(seconds=JOB_SECONDS, cancel=job.cancel):
                job.work()
        except Exception as exc:
            if not isinstance(exc, PlannerError):
                print(f"error: {job.name}: {type(exc).__name__}: {exc}", file=sys.stderr)
            if job.failed is not None:
                try:
                    job.failed(exc)
                except Exception as again:
                    print(f"error: {job.name}: {type(again).__name__}: {again}", file=sys.stderr)
