"""A tow point in a process of its own (towpoint/process.py), with a cheap fake tow point.

The wrapper must give the states the tow point gives in-process, bit for bit (advanced
directly or flown ahead with ``prefetch``); forward only the attributes its recipe names;
raise the child's errors at the call that asked for them (a TowflightError as it is, anything
else and the child's end as a TowPointProcessError naming the tow point); and leave no child
behind: after ``close``, after a run that completes or fails, and when the parent dies.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from towflight.body.drogue import Drogue
from towflight.cable.mesh import graded_arc_lengths
from towflight.cable.properties import CableProperties
from towflight.environment import Environment
from towflight.errors import SolverError, TowflightError
from towflight.simulation import Simulation, simulate
from towflight.towpoint import process
from towflight.towpoint.base import TowPointState
from towflight.towpoint.process import Recipe, TowPointProcess, TowPointProcessError

ROOT = Path(__file__).resolve().parents[2]


class FakeTowPoint:
    """A straight flight at 150 m/s nudged by the cable force (a toy integrator: the force
    enters the state through float arithmetic, so any change of a bit shows), with
    outputs; ``fail_at``: raise ``error`` when asked to fly to that time or later;
    ``exit_at``: end the process there (a crash)."""

    def __init__(
        self,
        fail_at: float = math.inf,
        error: Exception | None = None,
        exit_at=None,
        sleep_at=math.inf,
        sleep_s=0.0,
    ):
        self.fail_at, self.error, self.exit_at = fail_at, error, exit_at
        self.sleep_at, self.sleep_s = sleep_at, sleep_s
        self.position = np.zeros(3)
        self.velocity = np.array([150.0, 0.0, 0.0])
        self.time = 0.0
        self.calls = 0

    @property
    def flown(self) -> int:
        return self.calls

    def initial_velocity(self) -> np.ndarray:
        return np.array([150.0, 0.0, 0.0])

    def _state(self, force: np.ndarray) -> TowPointState:
        outputs = {"fake_speed_m_s": float(np.linalg.norm(self.velocity))}
        outputs["fake_force_x_N"] = float(force[0])
        return TowPointState(self.time, self.position.copy(), self.velocity.copy(), outputs)

    def start(self, tow_force: np.ndarray) -> TowPointState:
        self.__init__(self.fail_at, self.error, self.exit_at, self.sleep_at, self.sleep_s)
        return self._state(np.asarray(tow_force, float))

    def advance(self, time: float, tow_force: np.ndarray) -> TowPointState:
        if self.exit_at is not None and time >= self.exit_at:
            os._exit(3)
        if time >= self.fail_at:
            raise self.error
        if time >= self.sleep_at:
            _sleep(self.sleep_s)  # a slow flight, or one that hangs
        dt = time - self.time
        self.velocity = self.velocity + dt * np.sin(1e-3 * tow_force) / 3.0
        self.position = self.position + dt * self.velocity
        self.time = time
        self.calls += 1
        return self._state(np.asarray(tow_force, float))


_sleep = time.sleep


def _fake(**kwargs) -> FakeTowPoint:
    return FakeTowPoint(**kwargs)


def _wrapped(**kwargs) -> TowPointProcess:
    recipe = Recipe(_fake, (), name="the fake aircraft", attributes=("flown",))
    if kwargs:
        recipe = Recipe(lambda: _fake(**kwargs), name="the fake aircraft", attributes=("flown",))
    return TowPointProcess(recipe)


def _forces(steps: int) -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    return [rng.normal(0.0, 3000.0, 3) for _ in range(steps)]


def _same(a: TowPointState, b: TowPointState) -> bool:
    return (
        a.time == b.time
        and a.position.tobytes() == b.position.tobytes()
        and a.velocity.tobytes() == b.velocity.tobytes()
        and a.outputs == b.outputs
        and list(a.outputs) == list(b.outputs)
    )


def _gone(pid: int) -> bool:
    """Whether a process has ended (and was reaped, or is a zombie about to be)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


def test_the_states_are_the_in_process_ones_bit_for_bit_advanced_or_flown_ahead():
    here, there = FakeTowPoint(), _wrapped()
    try:
        assert np.array_equal(there.initial_velocity(), here.initial_velocity())
        start = np.array([-2500.0, 10.0, 300.0])
        assert _same(there.start(start), here.start(start))
        for n, force in enumerate(_forces(40), start=1):
            t = round(0.1 * n, 10)
            if n % 2:
                there.prefetch(t, force)  # flown while the parent does something else
            assert _same(there.advance(t, force), here.advance(t, force)), n
        assert there.flown == here.flown == 40  # a forwarded attribute
    finally:
        there.close()


def test_only_the_recipe_attributes_exist_and_they_are_kept_after_close():
    tow = _wrapped()
    tow.start(np.zeros(3))
    tow.advance(0.1, np.ones(3))
    # the loop's optional methods must not appear (state_at would change the substeps)
    assert getattr(tow, "state_at", None) is None and getattr(tow, "turn_rate", None) is None
    pid = tow.pid
    tow.close()
    assert not tow.running and _gone(pid)
    assert tow.flown == 1  # its last value
    tow.close()  # idempotent


def test_a_prefetch_must_be_collected_with_the_same_time_and_force():
    tow = _wrapped()
    try:
        tow.start(np.zeros(3))
        tow.prefetch(0.1, np.ones(3))
        with pytest.raises(RuntimeError, match="differs from the prefetched flight"):
            tow.advance(0.1, np.full(3, 2.0))
    finally:
        tow.close()


def test_a_towflight_error_in_the_child_comes_back_as_it_is():
    tow = _wrapped(fail_at=0.3, error=SolverError("the flight diverged: lower the gains"))
    try:
        tow.start(np.zeros(3))
        tow.advance(0.1, np.ones(3))
        tow.prefetch(0.2, np.ones(3))
        tow.advance(0.2, np.ones(3))
        tow.prefetch(0.3, np.ones(3))  # fails in the child: raised where it is collected
        assert tow.flown == 2  # the child still answers (the failure is held for advance)
        with pytest.raises(SolverError) as raised:
            tow.advance(0.3, np.ones(3))
        assert str(raised.value) == "the flight diverged: lower the gains"  # as in-process
        assert tow.running and tow.flown == 2  # it still serves after a failure
    finally:
        tow.close()


def test_any_other_error_in_the_child_is_a_towflight_error_naming_the_tow_point():
    tow = _wrapped(fail_at=0.2, error=ZeroDivisionError("float division by zero"))
    try:
        tow.start(np.zeros(3))
        tow.advance(0.1, np.ones(3))
        with pytest.raises(TowPointProcessError) as raised:
            tow.advance(0.2, np.ones(3))
        message = str(raised.value)
        assert "the fake aircraft" in message and "flying to t = 0.2 s" in message
        assert "ZeroDivisionError" in message and "float division by zero" in message
        assert "test_towpoint_process.py:" in message  # where in the child
    finally:
        tow.close()


def test_a_build_that_fails_raises_at_construction_and_leaves_no_child():
    def build():
        raise TowflightError("no such aircraft 'learjet99': use learjet35")

    with pytest.raises(TowflightError, match="no such aircraft 'learjet99'"):
        TowPointProcess(Recipe(build, name="the JSBSim aircraft learjet99"))


def test_a_child_that_dies_is_named_and_nothing_hangs():
    tow = _wrapped(exit_at=0.3)
    tow.start(np.zeros(3))
    tow.advance(0.1, np.ones(3))
    tow.prefetch(0.2, np.ones(3))
    tow.advance(0.2, np.ones(3))
    with pytest.raises(TowPointProcessError, match=r"exited with code 3 flying to t = 0\.3 s"):
        tow.advance(0.3, np.ones(3))
    assert not tow.running
    # killed from outside while flying ahead
    tow = _wrapped()
    tow.start(np.zeros(3))
    os.kill(tow.pid, signal.SIGKILL)
    tow.prefetch(0.1, np.ones(3))  # the write may still succeed: the failure comes at advance
    with pytest.raises(TowPointProcessError, match="was killed by SIGKILL"):
        tow.advance(0.1, np.ones(3))
    tow.close()


def test_the_child_ignores_ctrl_c_and_the_stop_signals():
    """The terminal's Ctrl-C reaches the whole process group: the parent stops the run after
    the step in progress, which needs the child to fly it."""
    tow = _wrapped()
    try:
        tow.start(np.zeros(3))
        for name in ("SIGINT", "SIGTERM", "SIGHUP"):
            os.kill(tow.pid, getattr(signal, name))
        time.sleep(0.05)
        assert tow.advance(0.1, np.ones(3)).time == 0.1 and tow.running
    finally:
        tow.close()


def test_the_child_ends_when_its_parent_is_killed():
    program = textwrap.dedent(
        """
        import os, signal, sys
        import numpy as np
        from towflight.schedule import Schedule
        from towflight.towpoint.prescribed import PrescribedPath
        from towflight.towpoint.process import Recipe, TowPointProcess
        path = (Schedule.constant(150.0), Schedule.constant(0.0), Schedule.constant(0.0))
        tow = TowPointProcess(Recipe(PrescribedPath, path))
        tow.start(np.zeros(3))
        print(tow.pid, flush=True)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, env=env)
    assert done.returncode == -signal.SIGKILL, done.stderr
    pid = int(done.stdout.split()[0])
    deadline = time.monotonic() + 10.0
    while not _gone(pid) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert _gone(pid)


def _simulation(tow, duration: float = 2.0) -> Simulation:
    env = Environment()
    arc = graded_arc_lengths(500.0, 11, 1.2)
    return Simulation(CableProperties(), arc, Drogue(31.0, 0.05, env), tow, env, 0.1, duration)


def test_a_run_gives_the_in_process_results_and_ends_the_child():
    here = simulate(_simulation(FakeTowPoint()))
    tow = _wrapped()
    pid = tow.pid
    there = simulate(_simulation(tow))
    assert here.status == there.status == "completed"
    assert not tow.running and _gone(pid)
    assert len(here.records) == len(there.records) == 21
    for a, b in zip(here.records, there.records, strict=True):
        assert a.nodes.tobytes() == b.nodes.tobytes()
        assert a.aircraft_position.tobytes() == b.aircraft_position.tobytes()
        assert a.aircraft_outputs == b.aircraft_outputs
    # a second run on the same simulation starts a new child and gives the same again
    again = simulate(_simulation(tow))
    assert again.records[-1].nodes.tobytes() == here.records[-1].nodes.tobytes()
    assert not tow.running


def test_a_run_whose_child_dies_keeps_its_steps_says_why_and_ends_clean():
    tow = _wrapped(exit_at=0.75)
    outcome = simulate(_simulation(tow))
    assert outcome.status == "failed"
    assert outcome.steps == 7 and len(outcome.records) == 8  # t = 0 to 0.7 kept
    assert "the process of the fake aircraft" in outcome.message
    assert "exited with code 3 flying to t = 0.8 s" in outcome.message
    assert not outcome.traceback  # the tow point's failure, not a bug of the loop
    assert not tow.running


def test_a_run_whose_child_raises_keeps_its_steps_and_the_tow_point_keeps_its_attributes():
    tow = _wrapped(fail_at=1.0, error=ValueError("the autopilot's state is not finite"))
    outcome = simulate(_simulation(tow))
    assert outcome.status == "failed" and outcome.steps == 9
    assert "the fake aircraft failed in its own process flying to t = 1 s" in outcome.message
    assert "ValueError" in outcome.message and "not finite" in outcome.message
    assert not tow.running and tow.flown == 9  # kept at close, for the summary


def test_where_jsbsim_flies_is_the_scenario_s_choice(monkeypatch):
    from towflight import assemble
    from towflight import scenario as scenario_io
    from towflight.errors import ScenarioError
    from towflight.towpoint import process

    assert assemble.flies_in_own_process("separate") and not assemble.flies_in_own_process("same")
    monkeypatch.setattr(process, "AVAILABLE", False)  # a platform that cannot fork
    with pytest.raises(ScenarioError, match='jsbsim_process = "separate" needs a platform'):
        assemble.flies_in_own_process("separate")
    assert not assemble.flies_in_own_process("same")
    with pytest.raises(ScenarioError) as raised:
        scenario_io.load(
            ROOT / "scenarios" / "coupled-level-turn.toml", ["tow.jsbsim_process=elsewhere"]
        )
    assert "[tow] jsbsim_process" in str(raised.value)
    assert "use one of same, separate" in str(raised.value)
    # the default: in the simulation's process
    sc = scenario_io.load(ROOT / "scenarios" / "coupled-level-turn.toml")
    assert sc["tow"]["jsbsim_process"] == "same"


def test_close_does_not_wait_for_a_child_that_hangs(monkeypatch):
    monkeypatch.setattr(process, "CLOSE_TIMEOUT_S", 0.2)
    tow = _wrapped(sleep_at=0.2, sleep_s=3600.0)
    tow.start(np.zeros(3))
    tow.advance(0.1, np.ones(3))
    tow.prefetch(0.2, np.ones(3))  # it hangs there
    pid = tow.pid
    started = time.monotonic()
    tow.close()
    assert time.monotonic() - started < 2.0
    assert _gone(pid) and not tow.running  # killed
    with pytest.raises(AttributeError, match="closed before it was read"):
        tow.flown  # noqa: B018 (a hung child's attributes are lost, and said so)


def test_ctrl_c_while_waiting_for_the_child_leaves_the_channel_usable_and_close_ends_it():
    """Without the runner's handler (a run from the API), Ctrl-C raises KeyboardInterrupt
    in the wait; the reply that was on its way is not lost, and close ends the child."""
    tow = _wrapped(sleep_at=0.2, sleep_s=0.3)
    tow.start(np.zeros(3))
    tow.advance(0.1, np.ones(3))
    timer = threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        tow.advance(0.2, np.ones(3))
    timer.join()
    pid = tow.pid
    assert tow.flown == 2  # the interrupted flight's reply is read first, then this one
    tow.close()
    assert _gone(pid) and tow.flown == 2
