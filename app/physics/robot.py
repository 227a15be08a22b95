"""A robot = a URDF (links: geometry, inertials, limits) + a YAML file (actuators, poses, …).

Both files are checked before use, and every refusal names the file and the link or field: a
moving link without inertial, with a non-positive mass or with a non-physical inertia tensor
would otherwise give a singular or meaningless mass matrix without a word.

The pinocchio model holds the links only (armature = 0): the rotor inertia J_m/r² belongs to the
actuators, and the simulator adds it itself. A Robot is immutable and shared by every session;
the pinocchio Data (scratch space) is per thread, so concurrent calls do not trample each other.
"""
from __future__ import annotations

import functools
import math
import re
import threading
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pinocchio as pin
import yaml
from scipy.optimize import minimize

from app import ROBOTS_DIR, ROOT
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


@dataclass(frozen=True, eq=False)
class JEffRange:
    """J_eff = J_m + r² d_kk(q) of one joint over the joint-limit box (motor side, kg m²)."""

    mean: float
    worst: float        # the largest J_eff (the slowest, most loaded case)
    min: float
    q_worst: np.ndarray


@dataclass(frozen=True, eq=False)
class Robot:
    name: str
    title: str
    source: Path                      # the YAML file
    urdf_path: Path
    model: pin.Model                  # links only, armature = 0
    actuators: tuple[Actuator, ...]   # one per joint, in model velocity order
    joint_names: tuple[str, ...]
    q_lower: np.ndarray               # rad (m for prismatic joints)
    q_upper: np.ndarray
    poses: dict[str, np.ndarray]
    home: str
    ee_frame: str
    visuals: tuple[Visual, ...] = ()
    provenance: str = ""
    _local: threading.local = field(default_factory=threading.local, init=False, repr=False)
    _j_eff_cache: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        if len(self.actuators) != self.model.nv:
            raise ValueError(f"{self.name}: {len(self.actuators)} actuators "
                             f"for {self.model.nv} joints")
        if not all(isinstance(a, Actuator) for a in self.actuators):
            raise TypeError(f"{self.name}: actuators must be Actuator instances")

    @property
    def nq(self) -> int:
        return self.model.nq

    def q_home(self) -> np.ndarray:
        return self.poses[self.home].copy()

    def __reduce__(self):
        """A robot travels to another process (a simulation worker) as its file and its motors:
        the receiver loads the file (once: loading is cached) and puts these motors in. The
        pinocchio model and the per-thread scratch space are rebuilt there, never pickled."""
        return (_restore, (str(self.source), self.actuators))

    def with_actuators(self, actuators: Sequence[Actuator]) -> Robot:
        """The same links with other motors (e.g. a lesson's slider on r or K_m)."""
        other = replace(self, actuators=tuple(actuators))
        object.__setattr__(other, "_j_eff_cache", self._j_eff_cache)  # same links, same d_kk range
        return other

    # --- dynamics of the links: D(q) q̈ + C(q, q̇) q̇ + g(q) = τ ---------------------------
    def _data(self) -> pin.Data:
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        M = pin.crba(self.model, self._data(), _vec(q))
        return np.triu(M) + np.triu(M, 1).T       # C++ fills only the upper triangle

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self._data(), _vec(q)).copy()

    def coriolis(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) in the Christoffel form (so that Ḋ − 2C is skew-symmetric)."""
        return pin.computeCoriolisMatrix(self.model, self._data(), _vec(q), _vec(v)).copy()

    def nle(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) q̇ + g(q)."""
        return pin.nonLinearEffects(self.model, self._data(), _vec(q), _vec(v)).copy()

    def disturbance(self, k: int, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
        """The course's d_k, so that τ_k = d_kk q̈_k + d_k:
        d_k = Σ_{j≠k} d_kj q̈_j + Σ_l c_kl q̇_l + g_k."""
        a = _vec(a)
        D_k = self.mass_matrix(q)[k]
        coupling = D_k @ a - D_k[k] * a[k]
        return float(coupling + self.coriolis(q, v)[k] @ _vec(v) + self.gravity(q)[k])

    def j_eff(self, k: int, q: np.ndarray) -> float:
        """J_eff = J_m + r² d_kk(q), the inertia joint k's motor sees (motor side)."""
        act = self.actuators[k]
        return float(act.Jm + act.r**2 * self.mass_matrix(q)[k, k])

    def j_eff_range(self, k: int, n_samples: int = 256) -> JEffRange:
        """J_eff of joint k over the joint limits of all joints (d_kk depends on the others).

        Deterministic: fixed-seed uniform samples, then the extreme samples refined by a bounded
        local search, so `worst` is the true worst case near the best sample. The search is on
        the links' d_kk alone, cached per (k, n) and shared with every robot made from this one
        by with_actuators (J_eff = J_m + r² d_kk has the same extremes whatever the motor).
        """
        key = (k, n_samples)
        if key not in self._j_eff_cache:
            self._j_eff_cache[key] = self._sample_dkk(k, n_samples)
        d_mean, d_max, d_min, q_worst = self._j_eff_cache[key]
        a = self.actuators[k]
        return JEffRange(mean=a.Jm + a.r**2 * d_mean, worst=a.Jm + a.r**2 * d_max,
                         min=a.Jm + a.r**2 * d_min, q_worst=q_worst)

    def _dkk(self, k: int, q: np.ndarray) -> float:
        return float(self.mass_matrix(q)[k, k])

    def _sample_dkk(self, k: int, n_samples: int) -> tuple[float, float, float, np.ndarray]:
        lo, hi = self.q_lower, self.q_upper
        Q = lo + (hi - lo) * np.random.default_rng(0).random((n_samples, self.nq))
        d = np.array([self._dkk(k, q) for q in Q])
        d_max, q_worst = self._refine(k, 1.0, Q[d.argmax()])
        d_min, _ = self._refine(k, -1.0, Q[d.argmin()])
        # clip: the mean of equal samples (a constant d_kk) may round one ulp past them
        return float(np.clip(d.mean(), d_min, d_max)), d_max, d_min, q_worst

    def _refine(self, k: int, sign: float, q0: np.ndarray) -> tuple[float, np.ndarray]:
        """Local search from q0 for the largest (sign = 1) or smallest (−1) d_kk in the box."""
        res = minimize(lambda q: -sign * self._dkk(k, q), q0, method="L-BFGS-B",
                       bounds=list(zip(self.q_lower, self.q_upper)))
        q = (res.x if sign * self._dkk(k, res.x) > sign * self._dkk(k, q0) else q0).copy()
        q.flags.writeable = False
        return self._dkk(k, q), q

    # --- kinematics --------------------------------------------------------------------------
    def fk(self, q: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """World pose (4x4) of every link that has visuals, in URDF order."""
        data = self._data()
        pin.framesForwardKinematics(self.model, data, _vec(q))
        links = dict.fromkeys(v.link for v in self.visuals)
        return [(name, data.oMf[self.model.getFrameId(name, pin.BODY)].homogeneous)
                for name in links]

    def ee_position(self, q: np.ndarray) -> np.ndarray:
        data = self._data()
        pin.framesForwardKinematics(self.model, data, _vec(q))
        return data.oMf[self.model.getFrameId(self.ee_frame)].translation.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """J(q), 6 x n at ee_frame, LOCAL_WORLD_ALIGNED: rows ẋ, ẏ, ż, ω_x, ω_y, ω_z (world axes)."""
        return pin.computeFrameJacobian(self.model, self._data(), _vec(q),
                                        self.model.getFrameId(self.ee_frame),
                                        pin.LOCAL_WORLD_ALIGNED).copy()


def _vec(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _restore(source: str, actuators: tuple[Actuator, ...]) -> Robot:
    base = _load(Path(source))
    return base if actuators == base.actuators else base.with_actuators(actuators)


def list_robots() -> list[str]:
    return sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml"))


def load_robot(name_or_path: str | Path) -> Robot:
    """'puma560' -> robots/puma560.yaml; a path to a YAML file works too. Cached (immutable)."""
    text = str(name_or_path)
    if isinstance(name_or_path, str) and "/" not in text and not text.endswith((".yaml", ".yml")):
        path = ROBOTS_DIR / f"{text}.yaml"
        if not path.is_file():
            known = ", ".join(list_robots())
            raise RobotFileError(f"{_show(path)}: no such robot (known: {known})")
    else:
        path = Path(name_or_path)
    return _load(path.resolve())


# --- loading and checking ------------------------------------------------------------------
def _show(path: Path) -> str:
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


@functools.lru_cache(maxsize=None)
def _load(path: Path) -> Robot:
    shown = _show(path)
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
        raise RobotFileError(f"{shown}: urdf: no such file {_show(urdf_path)}")
    visuals = _check_urdf(urdf_path)
    try:
        model = pin.buildModelFromUrdf(str(urdf_path))
    except Exception as exc:  # pinocchio raises plain RuntimeError/ValueError on bad URDFs
        raise RobotFileError(f"{_show(urdf_path)}: pinocchio refused it: {exc}") from None
    model.armature[:] = 0.0
    joint_names = tuple(model.names[1:])

    if not model.existFrame(doc["ee_frame"]):
        raise RobotFileError(f"{shown}: ee_frame: no frame '{doc['ee_frame']}' "
                             f"in {_show(urdf_path)}")
    actuators = _actuators(doc["actuators"], joint_names, shown)
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    poses = _poses(doc, joint_names, lower, upper, shown)
    if doc["home"] not in poses:
        raise RobotFileError(f"{shown}: home: '{doc['home']}' is not one of the poses "
                             f"({', '.join(poses)})")
    for arr in (lower, upper, *poses.values()):
        arr.flags.writeable = False
    return Robot(name=doc["name"], title=doc["title"], source=path, urdf_path=urdf_path,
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


def _angle(value: Any, where: str) -> float:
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
        q = np.array([_angle(v, f"{where}[{j}]") for j, v in enumerate(values)])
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
    shown = _show(path)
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
