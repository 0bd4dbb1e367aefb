"""The results writer's file work on a thread of its own, in order, failures carried back.

A flush's work after the loop has handed its levels over (their states joined, the body
end's values derived by one compiled call that releases the GIL, the writes of the chunk
files and of timeseries.csv, the checkpoint) needs nothing from the loop but the levels,
which are never changed once made. ``FileWorker`` runs these jobs one at a time, in the
order they were handed over, on one thread, so the files pass through exactly the states
they pass through when written inline (a part, then its rows, then the checkpoint that
counts them): a kill at any moment leaves a folder that ``--resume`` continues, as before.
The loop goes on with the next steps meanwhile; on a machine with a free core the time of
the compiled call and the writes leaves the run's wall time (the GIL-bound Python of a
flush does not).

At most ``MAX_JOBS`` jobs wait: a loop faster than its disk waits for it, and memory stays
bounded. The first job that fails stops the worker: every later hand-off, and ``close``,
raises ``ResultsWriteError`` naming the failure; the folder keeps what the jobs before it
wrote (its last checkpoint matches its files).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable

from towflight.errors import TowflightError

#: jobs handed over and not yet done, at most (a flush hands over two or three)
MAX_JOBS = 8


class ResultsWriteError(TowflightError):
    """Writing the results failed (on the writer's thread); the message says what failed."""


class FileWorker:
    """Runs jobs (callables without arguments) in order on one thread.

    Attributes:
        cpu: CPU time the thread spent in its jobs, s (``time.thread_time``).
    """

    def __init__(self) -> None:
        self._jobs: queue.Queue[Callable[[], None] | None] = queue.Queue(MAX_JOBS)
        self._failure: BaseException | None = None
        self.cpu = 0.0
        self._thread = threading.Thread(target=self._work, name="towflight-writer", daemon=True)
        self._thread.start()

    def _work(self) -> None:
        while True:
            job = self._jobs.get()
            try:
                if job is None:
                    return
                if self._failure is None:  # after a failure: nothing more is written
                    started = time.thread_time()
                    try:
                        job()
                    except BaseException as exc:  # noqa: BLE001 - carried to the loop's thread
                        self._failure = exc
                    finally:
                        self.cpu += time.thread_time() - started
            finally:
                self._jobs.task_done()

    def check(self) -> None:
        """Raise ``ResultsWriteError`` if a job has failed."""
        failure = self._failure
        if failure is not None:
            raise ResultsWriteError(
                f"writing the results failed ({type(failure).__name__}: {failure}); the "
                "folder keeps what was written before, up to its last checkpoint"
            ) from failure

    def submit(self, job: Callable[[], None]) -> None:
        """Hand ``job`` over (after every job handed before it); waits while ``MAX_JOBS``
        jobs wait. Raises the failure of an earlier job instead."""
        self.check()
        self._jobs.put(job)

    def wait(self) -> None:
        """Until every job handed over is done; raises the failure of one."""
        self._jobs.join()
        self.check()

    def close(self) -> None:
        """Finish the jobs handed over and stop the thread; raises the failure of one."""
        if self._thread.is_alive():
            self._jobs.put(None)
            self._thread.join()
        self.check()

    @property
    def failed(self) -> bool:
        return self._failure is not None
