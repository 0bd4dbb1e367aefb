"""A cable step's JSBSim steps in compiled code: JSBSim's property nodes read and written
through their C++ accessors, not through Python.

Each JSBSim step (120 a second) the flight reads 11 properties, runs the autopilot and writes
4-5 commands (``jsbsim_flight.Flight.fly_to_step``). Through the Python bindings that is 16
calls into ``_jsbsim``, a numba call with 14 arguments and a tuple back, and ``fdm.run()``:
about 5 us a JSBSim step besides JSBSim's own with warm caches, 20 us inside a coupled run,
where the interpreter, numba's dispatcher and the Cython wrappers find their caches cold after
JSBSim's step and the cable's solve (docs/performance.md, "Round 7: the coupled run").
``fly_steps`` does a cable step's JSBSim steps in one compiled call: before each one
``autopilot_io`` calls JSBSim's own ``SGPropertyNode::getDoubleValue()`` and
``setDoubleValue(double)`` on the same nodes (the functions the bindings call), converts the
units and takes the ground track as the Python loop did, and runs the same
``autopilot_kernel.autopilot_step`` on the same floats; then it calls the model's bound
``fdm.run`` through Python's C API, so a JSBSim error still arrives as the bindings' Python
exception. ``write_force`` writes the cable force the same way (and ``jsbsim_flight.
read_motion`` reads the tow point's state). The flight is the same bit for bit
(tests/unit/test_jsbsim_direct.py).

The accessors' addresses are the exported symbols of the jsbsim extension module; a node's
``SGPropertyNode*`` is the pointer its Python wrapper (``_jsbsim.FGPropertyNode``: the object
header, Cython's method table, then one ``SGSharedPtr``) holds. ``direct_access`` checks that
layout, reads every node both ways and writes every written node once before it is trusted;
any difference (another jsbsim build) returns None, and the flight keeps the Python loop. The
pointers stay valid while the wrappers live: ``PropertyNodes`` keeps them (its bound methods
hold them), and each ``SGSharedPtr`` holds a reference on its node; the flight keeps the bound
``fdm.run`` whose address ``access`` holds.
"""

from __future__ import annotations

import ctypes
import math
import struct
import sys
from collections.abc import Callable

import jsbsim
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from towflight.towpoint import jsbsim_units as units
from towflight.towpoint.autopilot_kernel import autopilot_step
from towflight.towpoint.jsbsim_nodes import PropertyNodes

#: the exported C++ accessors of the jsbsim extension module (Itanium ABI names):
#: double SGPropertyNode::getDoubleValue() const, bool SGPropertyNode::setDoubleValue(double)
GET_DOUBLE = "_ZNK14SGPropertyNode14getDoubleValueEv"
SET_DOUBLE = "_ZN14SGPropertyNode14setDoubleValueEd"
#: the jsbsim releases (major.minor) whose wrapper layout and symbols were read and checked:
#: the start-up check below compares values, but its first read through a wrongly laid out
#: wrapper would already call into memory that is not a property node, so another release
#: keeps the Python loop until its layout has been checked and added here
CHECKED_RELEASES = ("1.3",)

# ``access`` (uint64): the two accessors; Python's PyObject_CallNoArgs and Py_DecRef and the
# model's bound ``run`` (JSBSim's step, called as Python calls it); then the nodes: the
# measurement (PropertyNodes' order), the elevator, aileron and rudder commands, the tow
# force's x, y, z, the state (``PropertyNodes.STATE``), then each engine's throttle command
GETTER, SETTER, CALL, DECREF, RUN, MEASUREMENT = range(6)
SURFACES = MEASUREMENT + len(PropertyNodes.MEASUREMENT)
FORCE = SURFACES + len(PropertyNodes.SURFACES)
STATE = FORCE + 3
THROTTLES = STATE + len(PropertyNodes.STATE)
# ``progress`` (int64): the steps done, and the saturation bits changed at the last of them
STEPS, CHANGED = 0, 1

_METRES_PER_FOOT = units.METRES_PER_FOOT
_WORD = struct.calcsize("P")


@intrinsic
def _get_double(typingctx, function, node):  # noqa: ANN001, ANN202, ARG001
    """``((double (*)(const SGPropertyNode*)) function)(node)``: a member function called with
    ``this`` as its first argument (the Itanium C++ ABI)."""
    signature = types.float64(types.uint64, types.uint64)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202, ARG001
        pointer = ir.IntType(8).as_pointer()
        callee = builder.inttoptr(args[0], ir.FunctionType(ir.DoubleType(), [pointer]).as_pointer())
        return builder.call(callee, [builder.inttoptr(args[1], pointer)])

    return signature, codegen


@intrinsic
def _set_double(typingctx, function, node, value):  # noqa: ANN001, ANN202, ARG001
    """``((bool (*)(SGPropertyNode*, double)) function)(node, value)``, its result dropped."""
    signature = types.void(types.uint64, types.uint64, types.float64)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202, ARG001
        pointer = ir.IntType(8).as_pointer()
        function_type = ir.FunctionType(ir.IntType(8), [pointer, ir.DoubleType()])
        callee = builder.inttoptr(args[0], function_type.as_pointer())
        builder.call(callee, [builder.inttoptr(args[1], pointer), args[2]])
        return context.get_dummy_value()

    return signature, codegen


@intrinsic
def _call_no_args(typingctx, function, callable_object):  # noqa: ANN001, ANN202, ARG001
    """``((PyObject* (*)(PyObject*)) function)(callable_object)``: PyObject_CallNoArgs, the
    new reference (0 with Python's error indicator set if the call raised)."""
    signature = types.uint64(types.uint64, types.uint64)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202, ARG001
        pointer = ir.IntType(8).as_pointer()
        callee = builder.inttoptr(args[0], ir.FunctionType(pointer, [pointer]).as_pointer())
        result = builder.call(callee, [builder.inttoptr(args[1], pointer)])
        return builder.ptrtoint(result, ir.IntType(64))

    return signature, codegen


@intrinsic
def _release(typingctx, function, reference):  # noqa: ANN001, ANN202, ARG001
    """``((void (*)(PyObject*)) function)(reference)``: Py_DecRef."""
    signature = types.void(types.uint64, types.uint64)

    def codegen(context, builder, sig, args):  # noqa: ANN001, ANN202, ARG001
        pointer = ir.IntType(8).as_pointer()
        callee = builder.inttoptr(args[0], ir.FunctionType(ir.VoidType(), [pointer]).as_pointer())
        builder.call(callee, [builder.inttoptr(args[1], pointer)])
        return context.get_dummy_value()

    return signature, codegen


@njit(cache=True)
def read_node(access: np.ndarray, index: int) -> float:
    """The value of ``access[index]``'s node, through ``getDoubleValue``."""
    return _get_double(access[GETTER], access[index])


@njit(cache=True)
def write_node(access: np.ndarray, index: int, value: float) -> None:
    """Set ``access[index]``'s node to ``value``, through ``setDoubleValue``."""
    _set_double(access[SETTER], access[index], value)


@njit(cache=True)
def write_force(access: np.ndarray, x_n: float, y_n: float, z_n: float) -> None:
    """The tow force's components (N, LOCAL axes) written in lbf (``jsbsim_units.
    newtons_to_pounds``' arithmetic), as ``Flight.write_force`` writes them."""
    put, pound = access[SETTER], units.NEWTONS_PER_POUND_FORCE
    _set_double(put, access[FORCE], x_n / pound)
    _set_double(put, access[FORCE + 1], y_n / pound)
    _set_double(put, access[FORCE + 2], z_n / pound)


@njit(cache=True)
def autopilot_io(state: np.ndarray, program: np.ndarray, time: float, access: np.ndarray) -> int:
    """One autopilot call before a JSBSim step: the measurement read from JSBSim, the commands
    written to it (throttles, then elevator, aileron, rudder, as ``Flight.fly_to_step``'s
    Python loop); returns the saturation bits that changed (``autopilot_step``)."""
    get, a = access[GETTER], MEASUREMENT
    ft = _METRES_PER_FOOT
    throttle, elevator, aileron, rudder, changed = autopilot_step(
        state,
        program,
        time,
        _get_double(get, access[a]) * ft,  # true airspeed
        _get_double(get, access[a + 1]),  # height above sea level, m
        -_get_double(get, access[a + 2]) * ft,  # climb rate
        _get_double(get, access[a + 3]),  # roll
        _get_double(get, access[a + 4]),  # p
        _get_double(get, access[a + 5]),  # q
        _get_double(get, access[a + 6]),  # r
        _get_double(get, access[a + 7]),  # turn rate
        _get_double(get, access[a + 8]),  # sideslip
        # the ground track from north: atan2(east, north)
        math.atan2(_get_double(get, access[a + 9]), _get_double(get, access[a + 10])),
        True,
    )
    put = access[SETTER]
    for k in range(THROTTLES, access.shape[0]):
        _set_double(put, access[k], throttle)
    _set_double(put, access[SURFACES], elevator)
    _set_double(put, access[SURFACES + 1], aileron)
    _set_double(put, access[SURFACES + 2], rudder)
    return changed


@njit(cache=True)
def fly_steps(  # noqa: PLR0913
    state: np.ndarray,
    program: np.ndarray,
    access: np.ndarray,
    steps: int,
    target_steps: int,
    dt: float,
    progress: np.ndarray,
) -> None:
    """JSBSim's steps from step number ``steps`` up to ``target_steps``, ``autopilot_io``
    before each one, as ``Flight.fly_to_step``'s loop; the steps done and the saturation
    bits changed go to ``progress`` (``STEPS``, ``CHANGED``). It stops after a step at
    which a saturation changed (the caller logs it and calls again), and where ``run``
    raised: Python's error indicator is then set, and the caller gets JSBSim's exception
    as the cause of a SystemError (``progress`` holds the steps done before it)."""
    progress[STEPS], progress[CHANGED] = steps, 0
    while steps < target_steps:
        changed = autopilot_io(state, program, steps * dt, access)
        result = _call_no_args(access[CALL], access[RUN])
        if result == 0:
            return
        _release(access[DECREF], result)
        steps += 1
        progress[STEPS] = steps
        if changed:
            progress[CHANGED] = changed
            return


def _node_pointer(node: object) -> int | None:
    """The ``SGPropertyNode*`` a ``_jsbsim.FGPropertyNode`` wrapper holds, or None when the
    wrapper is not laid out as header, method table, one pointer."""
    kind = type(node)
    if kind.__name__ != "FGPropertyNode" or kind.__basicsize__ != 4 * _WORD:
        return None
    words = struct.unpack(f"{4}P", ctypes.string_at(id(node), 4 * _WORD))
    if words[1] != id(kind) or words[3] == 0 or words[3] % _WORD:
        return None
    return words[3]


def _accessors(module_file: str) -> tuple[int, int] | None:
    try:
        library = ctypes.CDLL(module_file)
        getter, setter = getattr(library, GET_DOUBLE), getattr(library, SET_DOUBLE)
    except (OSError, AttributeError):
        return None
    return ctypes.cast(getter, ctypes.c_void_p).value, ctypes.cast(setter, ctypes.c_void_p).value


def release(version: str) -> str:
    """A jsbsim version's release, major.minor ("1.3.3" -> "1.3")."""
    return ".".join(version.split(".")[:2])


def direct_access(nodes: PropertyNodes, run: Callable[[], bool]) -> np.ndarray | None:
    """The ``access`` array of ``fly_steps`` for these nodes and the model's ``run`` (the
    caller keeps ``run`` alive as long as the array), or None when this jsbsim build does
    not match what it assumes: every node's wrapper as expected and of one method table, the
    accessors found, each node read through them equal to its Python read bit for bit, and
    each node written (the commands, the tow force) written through them (its value plus a
    quarter), read back through Python and given its value again."""
    if release(jsbsim.__version__) not in CHECKED_RELEASES:
        return None
    force = nodes.force[1:]  # x, y, z (the magnitude 1 written at the trim stays)
    bound = (*nodes.measurement, *nodes.surfaces, *force, *nodes.state, *nodes.throttles)
    wrappers = [method.__self__ for method in bound]
    pointers = [_node_pointer(wrapper) for wrapper in wrappers]
    if None in pointers:  # before reading their method tables: only wrappers are that large
        return None
    tables = {struct.unpack("P", ctypes.string_at(id(w) + 2 * _WORD, _WORD))[0] for w in wrappers}
    module = sys.modules.get(type(wrappers[0]).__module__)
    accessors = _accessors(getattr(module, "__file__", None) or "")
    if len(tables) != 1 or accessors is None:
        return None
    python_api = (ctypes.pythonapi.PyObject_CallNoArgs, ctypes.pythonapi.Py_DecRef)
    calls = [ctypes.cast(function, ctypes.c_void_p).value for function in python_api]
    access = np.array([*accessors, *calls, id(run), *pointers], dtype=np.uint64)
    for index, wrapper in enumerate(wrappers, start=MEASUREMENT):
        through_accessor = read_node(access, index)
        if struct.pack("d", through_accessor) != struct.pack("d", wrapper.get_double_value()):
            return None
    written = [*range(SURFACES, STATE), *range(THROTTLES, access.size)]
    for index in written:
        wrapper = wrappers[index - MEASUREMENT]
        value = wrapper.get_double_value()
        write_node(access, index, value + 0.25)
        seen = wrapper.get_double_value()
        wrapper.set_double_value(value)
        if seen != value + 0.25:
            return None
    return access
