"""Loading a JSBSim aircraft with a tow force: our own models, or a bundled one given a tow point.

The aircraft is a JSBSim model: our own ``learjet35`` (repository folder ``aircraft/``, shipped
in the package: ``package_data.aircraft_dir``), or any aircraft bundled with the jsbsim package
by name (for example ``global5000``). Bundled models carry no tow point, so at load time a copy
of the model's XML with an ``<external_reactions>`` force named ``tow`` inserted (and its
``<output>`` blocks removed, so it writes no CSV) is written to a temporary folder outside the
repository, beside links to the model's other files; JSBSim's own engine and systems folders are
used unchanged. The temporary folder is deleted when its owner is garbage collected.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import weakref
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim
import numpy as np

from towflight.errors import TowflightError
from towflight.package_data import aircraft_dir
from towflight.towpoint import jsbsim_units as units

TOW_FORCE_NAME = "tow"
#: the tow force's properties
TOW = f"external_reactions/{TOW_FORCE_NAME}"

#: named tow points besides the model's own ("tail"): the cable's exit at the tail of an
#: underwing reel pod, structural frame (in), with the pod's side for the model's pod switch
#: (towflight/pod-side: its drag and the reel's mass, aircraft/learjet35/README.md)
POD_TOW_POINTS_IN: dict[str, dict[str, tuple[tuple[float, float, float], int]]] = {
    "learjet35": {
        "left_pod": ((345.0, -118.0, -40.0), -1),
        "right_pod": ((345.0, 118.0, -40.0), 1),
    },
}
TOW_POINT_NAMES = ("tail", "left_pod", "right_pod")
#: the reel's point masses of learjet35.xml: tail cone, left pod, right pod
_REEL_POINTMASS = {"tail": 2, "left_pod": 3, "right_pod": 4}
REEL_WEIGHT_LBS = 350.0


class AircraftModelError(TowflightError):
    """The aircraft model is unknown or does not load."""


class QuietLogger(jsbsim.FGLogger):
    """Keeps JSBSim's messages (the last few, for error messages) instead of printing them."""

    def __init__(self) -> None:
        super().__init__()
        self.messages: list[str] = []
        self._current: list[str] = []

    def set_level(self, level: object) -> None:
        self._current = []

    def file_location(self, filename: str, line: int) -> None:
        self._current.append(f"{filename}:{line}: ")

    def message(self, message: str) -> None:
        self._current.append(message)

    def format(self, format: object) -> None:  # noqa: A002 - the name is JSBSim's
        pass

    def flush(self) -> None:
        text = "".join(self._current).strip()
        if text:
            self.messages = [*self.messages[-19:], text]
        self._current = []


def _remove_folder(path: str) -> None:
    shutil.rmtree(path, ignore_errors=True)


# inches per unit of the length units JSBSim's XML accepts
_INCHES_PER = {
    "IN": 1.0,
    "FT": units.METRES_PER_FOOT / units.METRES_PER_INCH,
    "M": 1.0 / units.METRES_PER_INCH,
}


def _length_in(element: ET.Element, default_unit: str) -> float:
    """A length element (its own ``unit`` attribute, else ``default_unit``) in inches."""
    return float(element.text or 0.0) * _INCHES_PER[element.get("unit", default_unit).upper()]


def _location_in(location: ET.Element) -> np.ndarray:
    """A ``<location>`` element (unit on the element, default inches) in inches."""
    factor = _INCHES_PER[location.get("unit", "IN").upper()]
    return np.array([float(location.findtext(axis, "0")) * factor for axis in "xyz"])


def _default_tail_location(root: ET.Element) -> tuple[float, float, float]:
    """A tail tow point for a model without one, structural frame, in.

    On the centreline at the height of the empty CG, at the aerodynamic reference point plus the
    horizontal tail arm (the tail's quarter chord, near the aft end of the fuselage: for the
    global5000, 1163 in from its nose against a length of 96.9 ft = 1163 in).
    """
    aerorp = root.find("metrics/location[@name='AERORP']")
    arm = root.find("metrics/htailarm")
    if aerorp is None or arm is None:
        raise AircraftModelError(
            "the model has no AERORP location or horizontal tail arm to place a default tail "
            "tow point: pass tow_point_body_m"
        )
    reference = _location_in(aerorp)
    cg = root.find("mass_balance/location[@name='CG']")
    height = _location_in(cg)[2] if cg is not None else reference[2]
    return (float(reference[0] + _length_in(arm, "FT")), 0.0, float(height))


def _write_tow_model_copy(source_dir: Path, name: str) -> str:
    """Copy of a bundled model with the tow force inserted, in a new temporary folder.

    Returns the temporary folder (to be used as the aircraft path). The model's other files
    (autopilot, systems, init files) are symbolic links to the originals, not copies.
    """
    tree = ET.parse(source_dir / f"{name}.xml")
    root = tree.getroot()
    for output in root.findall("output"):
        root.remove(output)
    for old in root.findall("external_reactions"):
        for force in old.findall("force"):
            if force.get("name") == TOW_FORCE_NAME:
                old.remove(force)
    x, y, z = _default_tail_location(root)
    reactions = root.find("external_reactions")
    if reactions is None:
        reactions = ET.Element("external_reactions")
        # JSBSim reads the sections by name, but keep the usual order: before propulsion
        children = list(root)
        index = next((i for i, c in enumerate(children) if c.tag == "propulsion"), len(children))
        root.insert(index, reactions)
    force = ET.SubElement(
        reactions, "force", {"name": TOW_FORCE_NAME, "frame": "LOCAL", "unit": "LBS"}
    )
    location = ET.SubElement(force, "location", {"unit": "IN"})
    direction = ET.SubElement(force, "direction")
    for parent, values in ((location, (x, y, z)), (direction, (-1.0, 0.0, 0.0))):
        for axis, value in zip("xyz", values, strict=True):
            ET.SubElement(parent, axis).text = f"{value:.6f}"

    folder = tempfile.mkdtemp(prefix="towflight-jsbsim-")
    model_dir = Path(folder) / name
    model_dir.mkdir()
    tree.write(model_dir / f"{name}.xml", encoding="utf-8", xml_declaration=True)
    for entry in source_dir.iterdir():
        if entry.name != f"{name}.xml":
            (model_dir / entry.name).symlink_to(entry)
    return folder


def find_model(name: str, owner: object) -> tuple[str, str | None]:
    """The aircraft path to give JSBSim (a folder holding ``<name>/<name>.xml``), and the
    temporary folder of a bundled model's copy (None for our own models), deleted when
    ``owner`` is garbage collected."""
    own = aircraft_dir()  # our own models: <package>/aircraft/<name>/<name>.xml
    if (own / name / f"{name}.xml").is_file():
        return str(own), None
    bundled = Path(jsbsim.get_default_root_dir()) / "aircraft" / name
    if (bundled / f"{name}.xml").is_file():
        temporary = _write_tow_model_copy(bundled, name)
        weakref.finalize(owner, _remove_folder, temporary)
        return temporary, temporary
    raise AircraftModelError(
        f"unknown aircraft {name!r}: neither {own / name} nor a model "
        f"bundled with jsbsim ({bundled.parent}); use 'learjet35' or e.g. 'global5000'"
    )


def last_messages(logger: QuietLogger) -> str:
    """JSBSim's last few messages, for an error message."""
    return " | ".join(logger.messages[-3:]) or "no message from JSBSim"


def load_model(
    aircraft: str, aircraft_path: str, logger: QuietLogger, dt: float, tow_point: str
) -> jsbsim.FGFDMExec:
    """A fresh JSBSim instance of ``aircraft`` with the tow force, at the time step ``dt``
    (s), the reel fitted at ``tow_point``, its initial conditions run once (for the CG)."""
    # JSBSim prints its banner unless JSBSIM_DEBUG=0 is set before the constructor runs;
    # its other messages go to the logger (installed per thread)
    os.environ.setdefault("JSBSIM_DEBUG", "0")
    jsbsim.set_logger(logger)
    root = jsbsim.get_default_root_dir()
    fdm = jsbsim.FGFDMExec(root)
    fdm.set_debug_level(0)
    loaded = fdm.load_model_with_paths(
        aircraft,
        aircraft_path,
        os.path.join(root, "engine"),
        os.path.join(root, "systems"),
    )
    if not loaded or not fdm.get_property_manager().hasNode(f"{TOW}/magnitude"):
        raise AircraftModelError(
            f"JSBSim could not load {aircraft!r} with a tow force "
            f"({last_messages(logger)}); check the model's XML"
        )
    fdm.disable_output()  # no CSV or socket output, whatever the model asks for
    fdm.set_dt(dt)
    if aircraft in POD_TOW_POINTS_IN:
        fit_reel(fdm, aircraft, tow_point)
    # the mass balance (CG) is only computed by run_ic: run it once with the default
    # conditions so that the CG and the tow point offset are known before the trim
    fdm.run_ic()
    return fdm


def fit_reel(fdm: jsbsim.FGFDMExec, aircraft: str, tow_point: str) -> None:
    """Put the reel's mass where the cable leaves, and for a pod its drag and the tow force's
    location (before the first run_ic, which computes the mass balance)."""
    for name, index in _REEL_POINTMASS.items():
        weight = REEL_WEIGHT_LBS if name == tow_point else 0.0
        fdm[f"inertia/pointmass-weight-lbs[{index}]"] = weight
    if tow_point == "tail":
        fdm["towflight/pod-side"] = 0.0
        return
    location, side = POD_TOW_POINTS_IN[aircraft][tow_point]
    fdm["towflight/pod-side"] = float(side)
    for axis, value in zip("xyz", location, strict=True):
        fdm[f"{TOW}/location-{axis}-in"] = value


def cg_in(fdm: jsbsim.FGFDMExec) -> np.ndarray:
    """The centre of gravity, structural frame, in."""
    return np.array([fdm["inertia/cg-x-in"], fdm["inertia/cg-y-in"], fdm["inertia/cg-z-in"]])


def tow_location_in(fdm: jsbsim.FGFDMExec) -> np.ndarray:
    """The tow force's point of application, structural frame, in."""
    return np.array([fdm[f"{TOW}/location-{a}-in"] for a in "xyz"])
