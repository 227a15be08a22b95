"""Markdown: the joint data panel — every constant of the stepped joint an exercise may need, with
its unit, in the course's motor-side convention."""
from __future__ import annotations

from app.figures.common import fmt
from app.figures.data import JointData
from app.figures.motion import J_SCALE, J_UNIT


def joint_data_markdown(d: JointData) -> str:
    act = d.actuator
    rows = [
        "| | value |", "|---|---|",
        f"| R (armature resistance) | {fmt(act.R)} Ω |",
        f"| L (armature inductance) | {fmt(1e3 * act.L)} mH |",
        f"| K_m (torque constant) | {fmt(act.Km)} N·m/A |",
        f"| K_b (back-emf constant) | {fmt(act.Kb)} V·s/rad |",
        f"| J_m (rotor and gear) | {fmt(act.Jm / J_SCALE)} {J_UNIT} |",
        f"| B_m (viscous friction) | {fmt(act.Bm)} N·m·s/rad |",
        f"| B_eff = B_m + K_b K_m / R | {fmt(act.B_eff)} N·m·s/rad |",
        f"| K_m / R | {fmt(act.Km / act.R)} N·m/V |",
        f"| r = θ_s/θ_m (gear) | {fmt(act.r)} = 1/{fmt(1 / act.r)} |",
        f"| J_eff (design value) | {fmt(d.J_eff / J_SCALE)} {J_UNIT} |",
        f"| v_max (drive limit) | ±{fmt(act.v_max)} V |",
        f"| r d₀ (load held at rest, end of the step) | {fmt(d.r_d0)} N·m |",
        f"| controller period | {fmt(1e3 * d.period)} ms |",
    ]
    if d.friction is not None:
        tcp, tcn, tsp, tsn = d.friction
        rows.append(f"| T_c+, T_c− (Coulomb, sliding) | {fmt(tcp)}, {fmt(tcn)} N·m |")
        if (tsp, tsn) != (tcp, tcn):
            rows.append(f"| T_s+, T_s− (static, at rest) | {fmt(tsp)}, {fmt(tsn)} N·m |")
    head = f"{d.robot}, joint {d.joint + 1}, motor side (θ = θ_m = q/r):"
    return head + "\n\n" + "\n".join(rows)
