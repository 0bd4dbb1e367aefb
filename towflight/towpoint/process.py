"""A tow point in a process of its own: the JSBSim flight on the other core (issue 13).

``TowPointProcess`` implements the ``TowPoint`` protocol (towpoint/base.py) by forwarding
``initial_velocity``, ``start`` and ``advance`` to a tow point built in a child process from a
``Recipe``, over two pipes. Why: inside a coupled run, JSBSim's flight and the cable's solve
share one core's caches and evict each other's (JSBSim's 12 ``fdm.run()`` calls a cable step
cost about twice as much inside the run as alone: docs/performance.md). In a child, the flight
runs on the other core with caches of its own.

The arithmetic is the tow point's own, only elsewhere: forces and states cross the pipes as
Python floats (pickled exactly), so a run is bit for bit the in-process run.

Overlap (``prefetch``): the staggered coupling flies step n + 1 with the force of step n's
end. The loop knows that force right after step n's solve and may send it at once
(``prefetch(time, force)``); the child flies while the parent records and writes step n, and
the next ``advance`` with the same time and force collects the state.

Failures: an exception in the child comes back at the call that asked for it (a prefetched
flight's at the ``advance`` that collects it). A ``TowflightError`` is raised again as it is
(the same message as in-process); any other, and the child's ending (killed, crashed), as a
``TowPointProcessError`` naming the tow point, the call and the cause. The child ignores the
stop signals (SIGINT, SIGTERM, SIGHUP: the parent stops the run cleanly after the step in
progress, which needs the child) and ends when the parent closes the pipes or ends.

Start method: ``fork`` (the child starts from the parent's imports: the learjet35 tow point
is built and ready in ~0.1 s, against ~0.07 s in-process and ~1.2-1.6 s with ``spawn``, which
starts a new interpreter and imports numpy, numba and jsbsim again: ``python
benchmarks/coupled_ratio.py --startup``). Where the platform cannot fork (Windows) the
coupled run flies in-process. Forking is safe here because the parent has no other thread
when the run is assembled (towflight starts none on the run's path, numba's threading layer
is never initialised: no kernel is ``parallel``); a
start after ``close`` forks again from wherever the parent then is. The
recipe need not pickle (the child inherits it), but it is kept picklable (a module-level
builder, the scenario as data) so that a spawn could use it.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import select
import signal
import struct
import time
import traceback
import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from towflight.errors import TowflightError
from towflight.towpoint.base import TowPoint, TowPointState

#: whether this platform can fork (Linux, macOS; not Windows)
AVAILABLE = hasattr(os, "fork")

#: seconds the child is given to end after ``close`` before it is terminated
CLOSE_TIMEOUT_S = 2.0

_HEADER = struct.Struct("<Q")  # a message's length, then its pickle


class TowPointProcessError(TowflightError):
    """The tow point's process failed: it raised an error that is not a TowflightError, or
    it ended (was killed, crashed) while the run needed it."""


@dataclass(frozen=True)
class Recipe:
    """How the child builds its tow point: ``build(*args)``.

    Attributes:
        build: returns the tow point (best a module-level function with picklable
            ``args``: fork needs no pickling, a spawn would).
        args: its arguments.
        name: the tow point in messages, e.g. "the JSBSim aircraft learjet35".
        attributes: the tow point's attributes the parent may read (forwarded on demand;
            after ``close`` their last values), e.g. ``saturations``; any other attribute
            does not exist on the wrapper, as the loop's optional ones (``state_at``) must not.
    """

    build: Callable[..., TowPoint]
    args: tuple[Any, ...] = ()
    name: str = "the tow point"
    attributes: tuple[str, ...] = ()


#: the parent's ends of every open channel: a new child closes them, so that each pipe
#: has one reader and one writer and a process's end reads as end-of-file at the other
_PARENT_FDS: set[int] = set()


#: wake the reader with an eventfd (Linux) rather than the pipe's own wake-up: a pipe write
#: wakes its reader as "synchronous" (the writer about to wait), which the scheduler may
#: answer by running the reader on the writer's core, preempting it; an eventfd's is not
#: (measured in 3 of 4 alternated benchmarks faster: docs/performance.md, "Round 6: coupled")
WAKE_BY_EVENTFD = hasattr(os, "eventfd")


class _Channel:
    """Length-prefixed pickles over a raw pipe each way, the reader woken by an eventfd
    (``WAKE_BY_EVENTFD``; without, by the pipe). A message is one ``os.write`` and one
    ``os.read``; a reader waits on its eventfd, and on its pipe only for the other end's
    closing (a process's end reads as end-of-file)."""

    def __init__(
        self, read_fd: int, write_fd: int, wake_in: int | None = None, wake_out: int | None = None
    ) -> None:
        self.read_fd, self.write_fd = read_fd, write_fd
        self.wake_in, self.wake_out = wake_in, wake_out
        self._buffer = b""
        #: messages the other end has signalled that are not received yet
        self._signalled = 0
        if wake_in is not None:
            self._poll = select.poll()
            self._poll.register(wake_in, select.POLLIN)
            self._poll.register(read_fd, 0)  # its hang-up only: a write does not wake us

    def send(self, message: Any) -> None:
        data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
        view = memoryview(_HEADER.pack(len(data)) + data)
        # a message the pipe takes at once is signalled after it is written; a longer one
        # before, so that the reader drains the pipe while the writer fills it
        small = len(view) <= select.PIPE_BUF
        if self.wake_out is not None and not small:
            os.eventfd_write(self.wake_out, 1)
        while view:
            view = view[os.write(self.write_fd, view) :]
        if self.wake_out is not None and small:
            os.eventfd_write(self.wake_out, 1)

    def receive(self, timeout: float | None = None) -> Any:
        """The next message; EOFError when the other end has closed (or its process ended),
        TimeoutError after ``timeout`` s without it (None: wait). What has come of a message
        stays buffered (an interrupted wait loses nothing)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while len(self._buffer) < _HEADER.size:
            self._more(deadline)
        end = _HEADER.size + _HEADER.unpack_from(self._buffer)[0]
        while len(self._buffer) < end:
            self._more(deadline)
        buffer, self._buffer = self._buffer, self._buffer[end:]
        self._signalled = max(self._signalled - 1, 0)
        return pickle.loads(buffer[_HEADER.size : end])

    def _more(self, deadline: float | None) -> None:
        left = None if deadline is None else max(deadline - time.monotonic(), 0.0)
        if self.wake_in is not None and not self._signalled:
            # a signal, or the other end's hang-up
            if not self._poll.poll(None if left is None else 1e3 * left):
                raise TimeoutError
            with contextlib.suppress(BlockingIOError):  # the hang-up: nothing signalled
                self._signalled += os.eventfd_read(self.wake_in)
        elif left is not None and not select.select([self.read_fd], [], [], left)[0]:
            raise TimeoutError
        data = os.read(self.read_fd, 1 << 16)
        if not data:
            raise EOFError("the pipe was closed")
        self._buffer += data

    def close(self) -> None:
        for fd in (self.read_fd, self.write_fd, self.wake_in, self.wake_out):
            if fd is not None:
                _PARENT_FDS.discard(fd)
                with contextlib.suppress(OSError):
                    os.close(fd)


class _StateCoder:
    """A state as Python floats (exact) for the pipe; the outputs' names are sent only when
    they change (the values a step, the names once)."""

    def __init__(self) -> None:
        self.names: tuple[str, ...] = ()

    def encode(self, state: TowPointState) -> tuple:
        names = tuple(state.outputs)
        sent = None if names == self.names else names
        self.names = names
        values = tuple(state.outputs.values())
        return (state.time, state.position.tolist(), state.velocity.tolist(), values, sent)

    def decode(self, value: tuple) -> TowPointState:
        time, position, velocity, values, names = value
        if names is not None:
            self.names = names
        return TowPointState(
            time=time,
            position=np.array(position),
            velocity=np.array(velocity),
            outputs=dict(zip(self.names, values, strict=True)),
        )


def _failure(exc: BaseException) -> tuple:
    """An exception for the pipe: itself when it is a TowflightError that pickles, with its
    type, message and where it was raised (the last frame of its traceback)."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = f"{os.path.basename(frames[-1].filename)}:{frames[-1].lineno}" if frames else ""
    sent: BaseException | None = None
    if isinstance(exc, TowflightError):
        try:
            sent = pickle.loads(pickle.dumps(exc))
        except Exception:  # an exception whose arguments do not rebuild it
            sent = None
    return ("raise", sent, type(exc).__name__, str(exc), where)


def _serve(tow: Any, channel: _Channel) -> None:
    """The child's loop: one reply a request, in order, until ``close`` or the parent ends."""
    coder = _StateCoder()
    while True:
        try:
            request = channel.receive()
        except (EOFError, OSError):
            return  # the parent closed the pipe or ended
        operation = request[0]
        if operation == "close":
            return
        try:
            if operation == "advance":
                value = coder.encode(tow.advance(request[1], np.array(request[2])))
            elif operation == "start":
                value = coder.encode(tow.start(np.array(request[1])))
            elif operation == "initial_velocity":
                value = np.asarray(tow.initial_velocity(), float).tolist()
            elif operation == "get":
                value = getattr(tow, request[1])
            else:
                raise ValueError(f"unknown request {operation!r}")
        except Exception as exc:
            channel.send(_failure(exc))
            continue
        channel.send(("ok", value))


def _child_main(recipe: Recipe, fds: tuple[int | None, ...], parent_fds: tuple[int, ...]) -> None:
    """The child: ignore the stop signals (the parent stops the run), build, serve."""
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_IGN)
    for fd in {*parent_fds, *_PARENT_FDS}:  # so that the parent's end closing reads as
        with contextlib.suppress(OSError):  # the end here (and other children's as theirs)
            os.close(fd)
    _PARENT_FDS.clear()
    channel = _Channel(*fds)
    try:
        tow = recipe.build(*recipe.args)
    except Exception as exc:
        channel.send(_failure(exc))
        return
    channel.send(("ok", None))
    _serve(tow, channel)


class _Child:
    """A forked child's id and, once it has ended, its exit status (``os.fork`` itself, not
    multiprocessing, whose daemonic processes, as a sweep's workers are, may not fork)."""

    def __init__(self, pid: int) -> None:
        self.pid = pid
        #: the exit code, or minus the signal that ended it; None while it runs
        self.returncode: int | None = None

    def poll(self) -> int | None:
        if self.returncode is None:
            with contextlib.suppress(ChildProcessError):
                pid, status = os.waitpid(self.pid, os.WNOHANG)
                if pid:
                    self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float) -> int | None:
        deadline = time.monotonic() + timeout
        while self.poll() is None and time.monotonic() < deadline:
            time.sleep(0.001)
        return self.returncode

    def signal(self, number: int) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.kill(self.pid, number)


def _shutdown(child: _Child, channel: _Channel) -> None:
    """Ask the child to end, wait a little, then terminate it; close the pipes."""
    with contextlib.suppress(OSError):  # it may have ended already
        channel.send(("close",))
    channel.close()
    if child.wait(CLOSE_TIMEOUT_S) is None:
        child.signal(signal.SIGKILL)
        child.wait(CLOSE_TIMEOUT_S)


class TowPointProcess:
    """A tow point built and flown in a child process (the ``TowPoint`` protocol, plus
    ``prefetch`` and ``close``).

    The child is started at construction and waited for (so that the tow point's own
    construction errors, a bad aircraft name for instance, are raised here, as in-process);
    ``close`` ends it (the loop calls it when a run ends, however it ends), keeping the last
    values of the recipe's ``attributes``; a ``start`` after ``close`` starts a new child.
    """

    def __init__(self, recipe: Recipe) -> None:
        if not AVAILABLE:
            raise TowflightError("a tow point in its own process needs the fork start method")
        self.recipe = recipe
        self._process: _Child | None = None
        self._channel: _Channel | None = None
        self._finalizer: weakref.finalize | None = None
        self._kept: dict[str, Any] = {}
        #: the (time, force bytes) of a prefetched flight not collected yet
        self._pending: tuple[float, bytes] | None = None
        #: a prefetched flight's reply, received early (another request came first)
        self._received: tuple | None = None
        #: replies owed to calls that a Ctrl-C interrupted (read and dropped before the next)
        self._unanswered = 0
        self._launch()

    # ------------------------------------------------------------------ the child
    def _launch(self) -> None:
        request_read, request_write = os.pipe()
        reply_read, reply_write = os.pipe()
        if WAKE_BY_EVENTFD:  # one each way, shared by both processes
            flags = os.EFD_NONBLOCK | os.EFD_CLOEXEC
            wake_request, wake_reply = os.eventfd(0, flags), os.eventfd(0, flags)
        else:
            wake_request = wake_reply = None
        pid = os.fork()
        if pid == 0:  # the child: serve, then end without the parent's exit handlers
            code = 1
            try:
                child_fds = (request_read, reply_write, wake_request, wake_reply)
                _child_main(self.recipe, child_fds, (request_write, reply_read))
                code = 0
            finally:
                os._exit(code)
        os.close(request_read)
        os.close(reply_write)
        own = (reply_read, request_write, wake_reply, wake_request)
        _PARENT_FDS.update(fd for fd in own if fd is not None)
        self._process = _Child(pid)
        self._channel = _Channel(*own)
        self._coder = _StateCoder()
        self._finalizer = weakref.finalize(self, _shutdown, self._process, self._channel)
        self._pending = self._received = None
        try:
            self._receive("being built")
        except BaseException:
            self._discard()  # it failed to build (and has ended), or we were interrupted
            raise

    def _receive(self, doing: str) -> Any:
        """The child's next reply's value; its error raised here (``doing``: for the
        message)."""
        return self._result(self._reply(doing), doing)

    def _reply(self, doing: str, timeout: float | None = None) -> tuple:
        """The child's next reply as it came; a ``TowPointProcessError`` if it ended
        (TimeoutError after ``timeout`` s without a reply)."""
        assert self._channel is not None
        try:
            return self._channel.receive(timeout)
        except (EOFError, OSError):
            raise self._ended(doing) from None

    def _result(self, reply: tuple, doing: str) -> Any:
        if reply[0] == "ok":
            return reply[1]
        _, exc, kind, message, where = reply
        if exc is not None:
            exc.add_note(f"(raised in the process of {self.recipe.name}, {doing})")
            raise exc
        at = f" at {where}" if where else ""
        raise TowPointProcessError(
            f"{self.recipe.name} failed in its own process {doing}: {kind}{at}: {message}"
        )

    def _ended(self, doing: str) -> TowPointProcessError:
        """The error for a child that ended while a reply was awaited."""
        process = self._process
        assert process is not None
        code = process.wait(CLOSE_TIMEOUT_S)
        if code is None:
            how = "closed its pipe"
        elif code < 0:
            how = f"was killed by {signal.Signals(-code).name}"
        else:
            how = f"exited with code {code}"
        pid = process.pid
        self._discard()
        return TowPointProcessError(
            f"the process of {self.recipe.name} (pid {pid}) {how} {doing}; the run stops there "
            "(the steps before are kept)"
        )

    def _discard(self) -> None:
        """Forget a child that ended (its pipes closed, its finalizer run)."""
        if self._finalizer is not None:
            self._finalizer()
        self._process = self._channel = self._finalizer = None
        self._pending = self._received = None
        self._unanswered = 0

    def _request(self, doing: str, *message: Any) -> Any:
        if self._process is None:
            self._launch()
        assert self._channel is not None
        self._catch_up()
        try:
            self._channel.send(message)
        except OSError:
            raise self._ended(doing) from None
        self._unanswered += 1
        reply = self._reply(doing)
        self._unanswered -= 1
        return self._result(reply, doing)

    def _catch_up(self, timeout: float | None = None) -> None:
        """Read the replies the child owes before the next: those of calls a Ctrl-C
        interrupted (dropped), then the prefetched flight's (kept for its advance)."""
        while self._unanswered:
            self._reply("answering an interrupted call", timeout)
            self._unanswered -= 1
        if self._pending is not None and self._received is None:
            self._received = self._reply(f"flying to t = {self._pending[0]:g} s", timeout)

    # ------------------------------------------------------------------ protocol
    def initial_velocity(self) -> np.ndarray:
        return np.array(self._request("asked for its initial velocity", "initial_velocity"))

    def start(self, tow_force: np.ndarray) -> TowPointState:
        if self._pending is not None:  # a flight flown ahead for a run that ended
            self.close()
        force = np.asarray(tow_force, dtype=float).tolist()
        return self._coder.decode(self._request("starting (the trim)", "start", force))

    def prefetch(self, time: float, tow_force: np.ndarray) -> None:
        """Start flying to ``time`` with ``tow_force`` now; the ``advance`` with the same
        time and force collects the state."""
        if self._pending is not None:
            raise RuntimeError("a prefetched flight is not collected yet")
        if self._process is None:
            self._launch()
        assert self._channel is not None
        force = np.asarray(tow_force, dtype=float)
        # a child that has ended is found (and named) by the advance that collects this
        with contextlib.suppress(OSError):
            self._channel.send(("advance", time, force.tolist()))
        self._pending = (time, force.tobytes())

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        doing = f"flying to t = {time:g} s"
        force = np.asarray(tow_force, dtype=float)
        if self._pending is None:
            return self._coder.decode(self._request(doing, "advance", time, force.tolist()))
        if self._pending != (time, force.tobytes()):
            raise RuntimeError(
                f"advance({time}, {force}) differs from the prefetched flight "
                f"(t = {self._pending[0]}): the loop must advance as it prefetched"
            )
        if self._received is None:
            self._catch_up()  # (a Ctrl-C here leaves the flight pending, as it is)
        reply, self._pending, self._received = self._received, None, None
        return self._coder.decode(self._result(reply, doing))

    # ------------------------------------------------------------------ the rest
    def __getattr__(self, name: str) -> Any:
        if name.startswith("_") or name not in self.recipe.attributes:
            raise AttributeError(name)
        if self._process is None:
            if name in self._kept:
                return self._kept[name]
            raise AttributeError(f"{name}: the tow point's process was closed before it was read")
        return self._request(f"asked for {name}", "get", name)

    @property
    def running(self) -> bool:
        """Whether the child is alive (for tests and the benchmark)."""
        return self._process is not None and self._process.poll() is None

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    def close(self) -> None:
        """End the child, keeping the last values of the recipe's attributes (a child that
        has ended keeps those it had). Idempotent."""
        if self._process is None:
            return
        try:
            self._catch_up(CLOSE_TIMEOUT_S)
            for name in self.recipe.attributes:
                self._channel.send(("get", name))
                reply = self._reply(f"asked for {name}", CLOSE_TIMEOUT_S)
                self._kept[name] = self._result(reply, f"asked for {name}")
        except Exception:  # closing must not fail the run's end
            pass  # it failed, ended or hangs: what it had is what the run gets
        if self._process is not None:
            self._discard()  # a child that does not end is killed
