"""Write robots/puma560.urdf from the PUMA 560 table of Corke & Armstrong-Hélouvry (ICRA 1994).

    python robots/make_puma560.py          # rewrites robots/puma560.urdf next to this script

The table is standard DH: frame i sits at  T_{i-1,i} = Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)  in frame i-1.
A URDF revolute-z joint supplies the Rz(θ_i); so URDF link i is DH frame i-1 turned by θ_i, the
origin of joint i+1 in URDF link i is Tz(d_i)·Tx(a_i)·Rx(α_i), and the inertial of link i (COM and
principal inertias given in DH frame i) is placed with that same transform. q = 0 is the published
zero pose qz, and every angle means what it means in the table.

Actuator data (J_m, G, B, T_c) and the named poses live in robots/puma560.yaml, not here.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

PI = math.pi


@dataclass(frozen=True)
class Row:
    d: float
    a: float
    alpha: float
    m: float
    r: tuple[float, float, float]   # COM in DH frame i
    I: tuple[float, float, float]   # principal inertias about the COM, axes of DH frame i
    qlim_deg: float                 # symmetric joint limit ±qlim_deg


# Corke & Armstrong-Hélouvry, "A search for consensus among model parameters reported for the
# PUMA 560 robot", ICRA 1994, pp. 1608-1613 (SI units; d1 includes the pedestal).
TABLE = (
    Row(0.67183, 0.0, PI / 2, 0.0, (0.0, 0.0, 0.0), (0.0, 0.35, 0.0), 160),
    Row(0.0, 0.4318, 0.0, 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539), 110),
    Row(0.15005, 0.0203, -PI / 2, 4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125), 135),
    Row(0.4318, 0.0, PI / 2, 0.82, (0.0, 0.019, 0.0), (1.8e-3, 1.3e-3, 1.8e-3), 266),
    Row(0.0, 0.0, -PI / 2, 0.34, (0.0, 0.0, 0.0), (0.3e-3, 0.4e-3, 0.3e-3), 100),
    Row(0.0, 0.0, 0.0, 0.09, (0.0, 0.0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3), 266),
)

# Link 1: the paper found no mass (m1 = 0) and only the inertia about the joint-1 axis (its Iyy;
# DH frame 1 has y along z0). URDF/pinocchio need a positive mass and a physical tensor, and
# (0, 0.35, 0) is not one: a body with Iyy = 0.35 needs Ixx + Izz >= 0.35. The smallest physical
# completion is a flat disc normal to the axis, Ixx = Izz = Iyy/2. Neither choice changes any
# dynamics: link 1 only ever turns about that axis (so only Iyy enters D(q)) and its COM lies on
# the vertical axis (so its weight loads no joint).
LINK1_MASS = 1e-6
LINK1_I = (0.175, 0.35, 0.175)

# Link 3: the published (Ixx, Iyy, Izz) = (0.066, 0.086, 0.0125) is not a rigid body's: the
# triangle inequality needs Iyy <= Ixx + Izz = 0.0785 (the mass spread along y3 would be
# (Ixx - Iyy + Izz)/2 = -0.00375 kg m^2 < 0). We keep Iyy, the moment about the shoulder and
# elbow axes that dominates d_22, d_23, d_33, and raise the smaller-relative-change moment
# Ixx by 0.0075 to 0.0735 (+11 %), the least that makes the body physical (flat in y3). Ixx of
# link 3 only enters D(q) through d_11 (joint 1 turns link 3 about axes other than y3), by at most
# 0.0075 kg m^2, under 0.5 % of d_11 (>= 1.55 kg m^2 within the joint limits). Masses and COMs
# are untouched, so the published gravity torques still hold.
LINK3_I = (0.0735, 0.086, 0.0125)

GREY = ("grey", "0.35 0.36 0.38 1")
CREAM = ("cream", "0.87 0.84 0.76 1")
DARK = ("dark", "0.15 0.15 0.17 1")
ORANGE = ("orange", "0.95 0.55 0.15 1")
Y_TO_Z = (PI / 2, 0.0, 0.0)     # rpy that turns a cylinder (URDF: along z) to lie along -y/+y
X_TO_Z = (0.0, PI / 2, 0.0)     # ... along x

# Primitive visuals per URDF link, in that link's frame: (shape, size, xyz, rpy, material).
# cylinder size = (radius, length), box size = (x, y, z), sphere size = (radius,).
VISUALS = {
    "base_link": [
        ("cylinder", (0.11, 0.54), (0, 0, 0.27), (0, 0, 0), GREY),
        ("box", (0.40, 0.40, 0.03), (0, 0, 0.015), (0, 0, 0), GREY),
    ],
    "link1": [   # turret on top of the pedestal, carrying the shoulder axis at height d1
        ("cylinder", (0.10, 0.09), (0, 0, 0.585), (0, 0, 0), CREAM),
        ("cylinder", (0.10, 0.22), (0, 0.03, 0.67183), Y_TO_Z, DARK),
    ],
    "link2": [   # upper arm: along x (a2), elbow axis along z offset by d3
        ("box", (0.4318, 0.14, 0.10), (0.2159, 0, 0), (0, 0, 0), CREAM),
        ("cylinder", (0.075, 0.22), (0.4318, 0, 0.06), (0, 0, 0), DARK),
    ],
    "link3": [   # forearm: from DH frame 3 (at z = d3, x = a3) along its z axis (= +y here) for d4
        ("cylinder", (0.05, 0.4318), (0.0203, 0.2159, 0.15005), (-PI / 2, 0, 0), CREAM),
        ("box", (0.10, 0.10, 0.10), (0.0, 0.0, 0.15005), (0, 0, 0), CREAM),
    ],
    "link4": [   # wrist roll sleeve near the end of the forearm
        ("cylinder", (0.045, 0.08), (0, 0, 0.37), (0, 0, 0), DARK),
    ],
    "link5": [   # wrist pitch housing at the wrist centre
        ("cylinder", (0.04, 0.10), (0, 0, 0), (0, 0, 0), ORANGE),
    ],
    "link6": [   # tool flange: a disc on the approach axis and a key showing its x direction
        ("cylinder", (0.03, 0.03), (0, 0, 0.045), (0, 0, 0), DARK),
        ("box", (0.04, 0.01, 0.01), (0.02, 0, 0.06), (0, 0, 0), ORANGE),
    ],
}


def rx(alpha: float, v: tuple[float, float, float]) -> tuple[float, float, float]:
    c, s = math.cos(alpha), math.sin(alpha)
    return (v[0], c * v[1] - s * v[2], s * v[1] + c * v[2])


def dh_offset(row: Row, v: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> tuple[float, ...]:
    """A point given in DH frame i, expressed in URDF link i: Tz(d)·Tx(a)·Rx(α)·v."""
    w = rx(row.alpha, v)
    return (row.a + w[0], w[1], row.d + w[2])


def fmt(values) -> str:
    return " ".join(repr(float(x)) for x in values)


def visual_xml(shape: str, size, xyz, rpy, material) -> str:
    if shape == "cylinder":
        geom = f'<cylinder radius="{size[0]!r}" length="{size[1]!r}"/>'
    elif shape == "box":
        geom = f'<box size="{fmt(size)}"/>'
    else:
        geom = f'<sphere radius="{size[0]!r}"/>'
    return (f'    <visual>\n      <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>\n'
            f'      <geometry>{geom}</geometry>\n      <material name="{material[0]}"/>\n'
            f'    </visual>\n')


def link_xml(name: str, row: Row | None, mass: float = 0.0, inertia=(0.0, 0.0, 0.0)) -> str:
    out = f'  <link name="{name}">\n'
    if row is not None:
        out += (f'    <inertial>\n      <origin xyz="{fmt(dh_offset(row, row.r))}" '
                f'rpy="{fmt((row.alpha, 0.0, 0.0))}"/>\n      <mass value="{mass!r}"/>\n'
                f'      <inertia ixx="{inertia[0]!r}" ixy="0.0" ixz="0.0" iyy="{inertia[1]!r}" '
                f'iyz="0.0" izz="{inertia[2]!r}"/>\n    </inertial>\n')
    for v in VISUALS.get(name, []):
        out += visual_xml(*v)
    return out + "  </link>\n"


def joint_xml(name: str, kind: str, parent: str, child: str, prev: Row | None,
              qlim_deg: float | None = None) -> str:
    xyz = dh_offset(prev) if prev else (0.0, 0.0, 0.0)
    rpy = (prev.alpha, 0.0, 0.0) if prev else (0.0, 0.0, 0.0)
    out = (f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n'
           f'    <child link="{child}"/>\n    <origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>\n')
    if qlim_deg is not None:
        lim = math.radians(qlim_deg)
        out += ('    <axis xyz="0 0 1"/>\n'
                f'    <limit lower="{-lim!r}" upper="{lim!r}" effort="0" velocity="0"/>\n')
    return out + "  </joint>\n"


def urdf() -> str:
    out = ['<?xml version="1.0"?>\n',
           "<!-- GENERATED by robots/make_puma560.py from the table of Corke & Armstrong-Helouvry,\n"
           "     ICRA 1994. Do not edit: change the script and run it again.\n"
           "     Standard DH: joint i+1 origin in link i = Tz(d_i) Tx(a_i) Rx(alpha_i).\n"
           "     Link 1 mass 1e-6 kg and Ixx = Izz = 0.175, link 3 Ixx = 0.0735 (published\n"
           "     0.066 is not physical): see LINK1_* and LINK3_I in the script.\n"
           "     limit effort/velocity are required by the format and unused by armlab\n"
           "     (the drive is limited by v_max in puma560.yaml). -->\n",
           '<robot name="puma560">\n']
    for name, rgba in (GREY, CREAM, DARK, ORANGE):
        out.append(f'  <material name="{name}"><color rgba="{rgba}"/></material>\n')
    out.append(link_xml("base_link", None))
    parent, prev = "base_link", None
    for i, row in enumerate(TABLE, start=1):
        out.append(joint_xml(f"joint{i}", "revolute", parent, f"link{i}", prev, row.qlim_deg))
        if i == 1:
            out.append(link_xml("link1", row, LINK1_MASS, LINK1_I))
        elif i == 3:
            out.append(link_xml("link3", row, row.m, LINK3_I))
        else:
            out.append(link_xml(f"link{i}", row, row.m, row.I))
        parent, prev = f"link{i}", row
    # the tool frame is DH frame 6 itself (the table has no tool offset)
    out.append(joint_xml("tool_joint", "fixed", "link6", "tool", prev))
    out.append('  <link name="tool"/>\n</robot>\n')
    return "".join(out)


if __name__ == "__main__":
    target = Path(__file__).resolve().parent / "puma560.urdf"
    target.write_text(urdf(), encoding="utf-8")
    print(f"wrote {target}")
