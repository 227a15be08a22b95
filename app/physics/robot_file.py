"""Reading and checking a robot's files: the YAML (actuators, poses, end effector) and its URDF.

Both files are checked before use, and every refusal names the file and the link or field: a
moving link without inertial, with a non-positive mass or with a non-physical inertia tensor
would otherwise give a singular or meaningless mass matrix without a word.
read_robot_file(path) returns the fields of a Robot (app.physics.robot), which builds it.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pinocchio as pin
import yaml

from app import ROOT
from app.physics.motor import Actuator


class RobotFileError(ValueError):
    """A robot file (YAML or URDF) is refused; the message names the file and the field or link."""


@dataclass(frozen=True, eq=False)
class Visual:
    """One primitive shape of a link, for the 3D view. size: box (x, y, z), cylinder (radius,
    length) along its local z, sphere (radius,). origin: 4x4 pose in the link frame."""

    link: str
    shape: str
    size: tuple[float, ...]
    origin: np.ndarray
    rgba: tuple[float, float, float, float]



def show_path(path: Path) -> str:
    """path relative to the project root when inside it (for messages)."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


class _Loader(yaml.SafeLoader):
    """Safe YAML that refuses duplicate keys (PyYAML keeps the last one silently) and reads
    2e-4 as a number (YAML 1.1 wants a dot, 2.0e-4, and reads 2e-4 as text)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {key!r}",
                                                        key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)[eE][-+]?\d+$"), list("-+0123456789."))

_TOP_REQUIRED = ("name", "title", "urdf", "ee_frame", "home", "poses", "actuators")
_TOP_OPTIONAL = ("poses_beyond_limits", "provenance")
_ACT_REQUIRED = ("joint", "Jm", "Bm", "R", "L", "Km", "Kb", "v_max")
_ACT_OPTIONAL = ("G", "r", "Tc", "illustrative")
_ACT_NUMBERS = ("Jm", "G", "r", "Bm", "Tc", "R", "L", "Km", "Kb", "v_max")
_POSITIVE = ("Jm", "R", "L", "Km", "Kb", "v_max")
_NUM = r"(\d+(?:\.\d*)?)"
_PI_EXPR = re.compile(rf"^\s*([+-]?)\s*(?:{_NUM}\s*\*\s*)?pi\s*(?:/\s*{_NUM})?\s*$")


def read_robot_file(path: Path) -> dict[str, Any]:
    """The checked contents of a robot's YAML file and its URDF, as Robot's keyword arguments."""
    shown = show_path(path)
    if not path.is_file():
        raise RobotFileError(f"{shown}: no such file")
    try:
        doc = yaml.load(path.read_text(encoding="utf-8"), Loader=_Loader)
    except yaml.YAMLError as exc:
        raise RobotFileError(f"{shown}: not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise RobotFileError(f"{shown}: must be a mapping of {', '.join(_TOP_REQUIRED)}")
    _check_keys(doc, _TOP_REQUIRED, _TOP_OPTIONAL, shown)
    for key in ("name", "title", "urdf", "ee_frame", "home", "provenance"):
        if key in doc and not isinstance(doc[key], str):
            raise RobotFileError(f"{shown}: {key}: must be a string, got {doc[key]!r}")
    if doc["name"] != path.stem:
        raise RobotFileError(f"{shown}: name: must be the file's name '{path.stem}' "
                             f"(robots are found by file name), got {doc['name']!r}")

    urdf_path = (path.parent / doc["urdf"]).resolve()
    if not urdf_path.is_file():
        raise RobotFileError(f"{shown}: urdf: no such file {show_path(urdf_path)}")
    visuals = _check_urdf(urdf_path)
    try:
        model = pin.buildModelFromUrdf(str(urdf_path))
    except Exception as exc:  # pinocchio raises plain RuntimeError/ValueError on bad URDFs
        raise RobotFileError(f"{show_path(urdf_path)}: pinocchio refused it: {exc}") from None
    model.armature[:] = 0.0
    joint_names = tuple(model.names[1:])

    if not model.existFrame(doc["ee_frame"]):
        raise RobotFileError(f"{shown}: ee_frame: no frame '{doc['ee_frame']}' "
                             f"in {show_path(urdf_path)}")
    actuators = _actuators(doc["actuators"], joint_names, shown)
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    poses = _poses(doc, joint_names, lower, upper, shown)
    if doc["home"] not in poses:
        raise RobotFileError(f"{shown}: home: '{doc['home']}' is not one of the poses "
                             f"({', '.join(poses)})")
    for arr in (lower, upper, *poses.values()):
        arr.flags.writeable = False
    return dict(name=doc["name"], title=doc["title"], source=path, urdf_path=urdf_path,
                model=model, actuators=actuators, joint_names=joint_names, q_lower=lower,
                q_upper=upper, poses=poses, home=doc["home"], ee_frame=doc["ee_frame"],
                visuals=visuals, provenance=doc.get("provenance", "").strip())


def _check_keys(doc: dict, required: Sequence[str], optional: Sequence[str], where: str) -> None:
    missing = [k for k in required if k not in doc]
    if missing:
        raise RobotFileError(f"{where}: missing {', '.join(missing)}")
    unknown = [str(k) for k in doc if k not in required and k not in optional]
    if unknown:
        raise RobotFileError(f"{where}: unknown {', '.join(unknown)} "
                             f"(allowed: {', '.join((*required, *optional))})")


def _number(value: Any, where: str, rule: str = "") -> float:
    """A finite number obeying rule ('> 0', '>= 0', '<= 0' or ''), else a RobotFileError."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = {"": True, "> 0": value > 0, ">= 0": value >= 0, "<= 0": value <= 0}[rule]
    if not ok:
        rule = f" {rule}" if rule else ""
        raise RobotFileError(f"{where}: must be a number{rule}, got {value!r}")
    return float(value)


def _actuators(raw: Any, joint_names: tuple[str, ...], shown: str) -> tuple[Actuator, ...]:
    if not isinstance(raw, list) or len(raw) != len(joint_names):
        count = len(raw) if isinstance(raw, list) else "no list of"
        raise RobotFileError(f"{shown}: actuators: {count} entries for {len(joint_names)} movable "
                             f"joints ({', '.join(joint_names)}); give one per joint in that order")
    return tuple(_actuator(entry, f"{shown}: actuators[{i}]", joint_names, i)
                 for i, entry in enumerate(raw))


def _actuator(entry: Any, where: str, joint_names: tuple[str, ...], i: int) -> Actuator:
    if not isinstance(entry, dict):
        raise RobotFileError(f"{where}: must be a mapping, got {entry!r}")
    _check_keys(entry, _ACT_REQUIRED, _ACT_OPTIONAL, where)
    joint = entry["joint"]
    if joint not in joint_names:
        raise RobotFileError(f"{where}.joint: no movable joint {joint!r} in the URDF "
                             f"(movable joints: {', '.join(joint_names)})")
    if joint != joint_names[i]:
        raise RobotFileError(f"{where}.joint: expected '{joint_names[i]}' (actuators follow the "
                             f"URDF chain order {', '.join(joint_names)}), got {joint!r}")
    values = {k: _number(entry[k], f"{where}.{k}", "> 0" if k in _POSITIVE else ">= 0")
              for k in _ACT_REQUIRED[1:]}
    if ("G" in entry) == ("r" in entry):
        raise RobotFileError(f"{where}: give exactly one of G (= θ_m/q) or r (= q/θ_m)")
    if "G" in entry:
        G = _number(entry["G"], f"{where}.G")
        if abs(G) < 1:
            raise RobotFileError(f"{where}.G: |G| = θ_m/q must be >= 1 (a reduction), got {G!r}")
        values["r"] = 1.0 / abs(G)
    else:
        values["r"] = _number(entry["r"], f"{where}.r", "> 0")
    tc = entry.get("Tc", [0.0, 0.0])
    if not isinstance(tc, list) or len(tc) != 2:
        raise RobotFileError(f"{where}.Tc: must be [Tc+, Tc-] (motor side, N m), got {tc!r}")
    illustrative = entry.get("illustrative", [])
    if not isinstance(illustrative, list) or any(f not in _ACT_NUMBERS for f in illustrative):
        raise RobotFileError(f"{where}.illustrative: must be a list of field names among "
                             f"{', '.join(_ACT_NUMBERS)}, got {illustrative!r}")
    try:
        return Actuator(**values, tau_c_pos=_number(tc[0], f"{where}.Tc[0]", ">= 0"),
                        tau_c_neg=_number(tc[1], f"{where}.Tc[1]", "<= 0"),
                        illustrative=bool(illustrative))
    except ValueError as exc:
        raise RobotFileError(f"{where} (joint '{joint}'): {exc}") from None


def parse_angle(value: Any, where: str) -> float:
    """A number, or a string like 'pi/2', '-3*pi/4' (exact named poses stay readable)."""
    if isinstance(value, str):
        m = _PI_EXPR.match(value)
        if m:
            sign = -1.0 if m.group(1) == "-" else 1.0
            return sign * float(m.group(2) or 1) * math.pi / float(m.group(3) or 1)
    try:
        return _number(value, where)
    except RobotFileError:
        raise RobotFileError(f"{where}: must be a number or a multiple of pi like '-pi/2', "
                             f"got {value!r}") from None


def _poses(doc: dict, joint_names: tuple[str, ...], lower: np.ndarray, upper: np.ndarray,
           shown: str) -> dict[str, np.ndarray]:
    raw, n = doc["poses"], len(joint_names)
    if not isinstance(raw, dict) or not raw:
        raise RobotFileError(f"{shown}: poses: must be a mapping name -> [q_1 .. q_{n}], "
                             f"got {raw!r}")
    beyond = doc.get("poses_beyond_limits", [])
    if not isinstance(beyond, list) or any(b not in raw for b in beyond):
        raise RobotFileError(f"{shown}: poses_beyond_limits: must list names of poses, "
                             f"got {beyond!r}")
    poses = {}
    for name, values in raw.items():
        where = f"{shown}: poses.{name}"
        if not isinstance(values, list) or len(values) != n:
            raise RobotFileError(f"{where}: must be a list of {n} joint values, got {values!r}")
        q = np.array([parse_angle(v, f"{where}[{j}]") for j, v in enumerate(values)])
        for j in range(n):
            if name not in beyond and not lower[j] - 1e-9 <= q[j] <= upper[j] + 1e-9:
                raise RobotFileError(
                    f"{where}[{j}] (joint '{joint_names[j]}'): {q[j]:.6g} is outside the joint "
                    f"limits [{lower[j]:.6g}, {upper[j]:.6g}] (list it in poses_beyond_limits "
                    f"if that is intended)")
        poses[str(name)] = q
    return poses


# --- URDF checks (before pinocchio, which would accept a massless moving link) --------------
_MOVABLE = ("revolute", "prismatic")


def _floats(text: str | None, count: int, where: str) -> list[float]:
    try:
        values = [float(x) for x in (text or "").split()]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(x) for x in values):
        wanted = "a number" if count == 1 else f"{count} numbers"
        raise RobotFileError(f"{where}: must be {wanted}, got {text!r}")
    return values


def _pose(elem: ET.Element | None, where: str) -> np.ndarray:
    T = np.eye(4)
    if elem is not None:
        T[:3, 3] = _floats(elem.get("xyz", "0 0 0"), 3, f"{where} xyz")
        T[:3, :3] = pin.rpy.rpyToMatrix(*_floats(elem.get("rpy", "0 0 0"), 3, f"{where} rpy"))
    T.flags.writeable = False
    return T


def _check_inertial(link: ET.Element, where: str) -> None:
    inertial = link.find("inertial")
    mass_elem = inertial.find("mass")
    if mass_elem is None:
        raise RobotFileError(f"{where}: <inertial> has no <mass value=...>")
    mass = _floats(mass_elem.get("value"), 1, f"{where}: mass")[0]
    if not mass > 0:
        raise RobotFileError(f"{where}: mass must be > 0 (got {mass!r})")
    tensor = inertial.find("inertia")
    if tensor is None:
        raise RobotFileError(f"{where}: <inertial> has no <inertia .../>")
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    xx, xy, xz, yy, yz, zz = (_floats(tensor.get(k), 1, f"{where}: inertia {k}")[0] for k in names)
    moments = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
    if not moments[0] > 0:
        raise RobotFileError(f"{where}: inertia tensor must be positive definite "
                             f"(principal moments {np.round(moments, 12).tolist()})")
    a, b, c = moments   # ascending: the triangle inequality can only fail for the largest
    if c > a + b + 1e-9 * (a + b + c):
        raise RobotFileError(f"{where}: inertia violates the triangle inequality: principal moment "
                             f"{c:.6g} > {a:.6g} + {b:.6g} (no rigid body has this)")


def _check_urdf(path: Path) -> tuple[Visual, ...]:
    """Check links and joints of a URDF and return its primitive visuals."""
    shown = show_path(path)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise RobotFileError(f"{shown}: not valid XML: {exc}") from None
    links = {link.get("name"): link for link in root.findall("link")}
    children: dict[str, list[tuple[str, str, str]]] = {}
    for joint in root.findall("joint"):
        name, kind = joint.get("name"), joint.get("type")
        where = f"{shown}: joint '{name}'"
        parent, child = joint.find("parent"), joint.find("child")
        ends = [e.get("link") if e is not None else None for e in (parent, child)]
        if any(e not in links for e in ends):
            raise RobotFileError(f"{where}: needs <parent link=...> and <child link=...> "
                                 f"naming links of the file, got {ends}")
        if kind not in (*_MOVABLE, "fixed"):
            raise RobotFileError(f"{where}: type '{kind}' is not supported "
                                 f"(use revolute or prismatic with <limit>, or fixed)")
        if kind in _MOVABLE:
            limit = joint.find("limit")
            limit = {} if limit is None else limit.attrib
            lo, hi = (_floats(limit.get(k), 1, f"{where}: limit {k}")[0]
                      for k in ("lower", "upper"))
            if not lo < hi:
                raise RobotFileError(f"{where}: limit lower must be < upper, got {lo!r}, {hi!r}")
        children.setdefault(ends[0], []).append((name, kind, ends[1]))

    def check_body(link: str, moved_by: str | None) -> None:
        """`link` and the links fixed to it form one body, moved by joint `moved_by` (None: the
        fixed base, whose inertia does not matter). A moving body needs an inertial, and each
        inertial in it must be physical; the bodies further down are checked on the way."""
        body, stack = [], [link]
        while stack:
            name = stack.pop()
            body.append(name)
            for joint, kind, child in children.get(name, []):
                if kind == "fixed":
                    stack.append(child)
                else:
                    check_body(child, joint)
        if moved_by is None:
            return
        with_inertial = [n for n in body if links[n].find("inertial") is not None]
        if not with_inertial:
            raise RobotFileError(f"{shown}: link '{link}': moved by joint '{moved_by}' but has no "
                                 f"<inertial> (nor has any link fixed to it)")
        for name in with_inertial:
            _check_inertial(links[name], f"{shown}: link '{name}'")

    is_child = {c for kids in children.values() for _, _, c in kids}
    for root_link in links:
        if root_link not in is_child:
            check_body(root_link, None)
    return _visuals(root, links, shown)


def _visuals(root: ET.Element, links: dict[str, ET.Element], shown: str) -> tuple[Visual, ...]:
    named = {}
    for mat in root.findall("material"):
        color = mat.find("color")
        if color is not None:
            named[mat.get("name")] = tuple(_floats(color.get("rgba"), 4, f"{shown}: material rgba"))
    out = []
    for name, link in links.items():
        for visual in link.findall("visual"):
            where = f"{shown}: link '{name}': visual"
            geometry = visual.find("geometry")
            shape = geometry[0] if geometry is not None and len(geometry) else None
            if shape is None or shape.tag not in ("box", "cylinder", "sphere"):
                raise RobotFileError(f"{where}: only box, cylinder and sphere geometry is "
                                     f"supported (no meshes: the browser loads no mesh files), got "
                                     f"{shape.tag if shape is not None else 'nothing'}")
            if shape.tag == "box":
                size = _floats(shape.get("size"), 3, f"{where} box size")
            elif shape.tag == "cylinder":
                size = [*_floats(shape.get("radius"), 1, f"{where} radius"),
                        *_floats(shape.get("length"), 1, f"{where} length")]
            else:
                size = _floats(shape.get("radius"), 1, f"{where} radius")
            rgba = (0.6, 0.6, 0.6, 1.0)
            mat = visual.find("material")
            if mat is not None:
                color = mat.find("color")
                rgba = (tuple(_floats(color.get("rgba"), 4, f"{where} rgba")) if color is not None
                        else named.get(mat.get("name"), rgba))
            out.append(Visual(link=name, shape=shape.tag, size=tuple(size),
                              origin=_pose(visual.find("origin"), where), rgba=rgba))
    return tuple(out)
