"""`armlab run task-track …`: its options, the run, and the lines printed without --json."""
from __future__ import annotations

import argparse
import time

from app.experiments.joint_track.cli import parse_set
from app.experiments.task_track.spec import FEEDBACK, JOINT_LAWS, MODES, OWNERS, PARAMS, PATHS, PER_JOINT, SCHEMES, load
from app.params import ParamError

HELP = ("the end effector follows a line or a half circle from A to B: the IGM on one aspect then joint loops "
        "(scheme igm), or a loop closed on x (inverse-jacobian, transpose-jacobian, cartesian-fl, impedance)")

UNITS = {
    "points": "m, world (base) frame", "orientation_rpy": "rad, R = Rz(yaw)·Ry(pitch)·Rx(roll)",
    "path errors": "m: |x* − x| of the tip at the same time (max_path_error, final_error), distance from "
                   "the path (max_off_path); max_orientation_error rad",
    "peak_joint_speed": "rad/s at the link, per joint: reference (q̇*, or a jump of q* over dt), simulated, "
                        "limit (r K_m v_max / (R B_eff), the no-load speed at v_max)",
    "joint errors": "q* − q at the link, rad, per joint", "peak_torque": "N·m", "peak_voltage": "V",
    "sigma": "σ_min of J's task rows (planar m/rad; PUMA mixed m/rad, rad/rad)",
    "warnings": "σ_min below threshold from t to t_end (above 1.2 × threshold), s; kind and σ_min at the least",
    "times": "s", "us_per_step": "µs of wall clock per control step (this machine)",
    "plan_s, run_s": "wall clock s: resolving and planning q*(t); simulating and measuring",
    "Kp_x, Kd_x": "N/m, N·s/m per task axis (planar: the plane's two axes; PUMA: x, y, z, then the "
                  "orientation's in N·m/rad, N·m·s/rad)",
    "wall": "m from A along A → B, the wall standing across the path (its normal along B − A)",
    "contact_force": "N, the wall's normal force on the tip: peak, final, predicted (the rest against the wall)",
}


def add_arguments(run: argparse.ArgumentParser) -> None:
    run.add_argument("--robot", default="puma560")
    run.add_argument("--scheme", default="igm", choices=list(SCHEMES))
    run.add_argument("--path", default="line", choices=list(PATHS))
    run.add_argument("--from", dest="x_from", metavar="A", required=True,
                     help="start: a named pose (its end-effector position) or x,y,z in m (world)")
    run.add_argument("--to", dest="x_to", metavar="B", required=True, help="end: as --from")
    run.add_argument("--aspect", help="the IGM's aspect, e.g. 'elbow up' or 'right, elbow down, no flip' "
                                      "(default: the aspect of --from's pose, else the home pose's)")
    run.add_argument("--orientation", metavar="POSE|R,P,Y",
                     help="PUMA: the orientation held, a pose name or roll,pitch,yaw in rad "
                          "(default: --from's pose's, else the home pose's)")
    run.add_argument("--joint-law", choices=list(JOINT_LAWS),
                     help="scheme igm: the joint loops' controller (default pd)")
    run.add_argument("--mode", choices=list(MODES),
                     help="default voltage for scheme igm; the feedback schemes act in torque mode")
    run.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help=", ".join(PARAMS) + f" ({', '.join(PER_JOINT)}: one value or comma-separated per joint)")
    run.add_argument("--duration", type=float, default=2.0, help="seconds simulated in all (T_move of them moving)")
    run.add_argument("--json", action="store_true", help="print one JSON object")


def _numbers(text: str | None, what: str):
    """A pose name as it is, or comma-separated numbers (multiples of pi allowed, e.g. pi/2)."""
    from app.physics.robot_file import RobotFileError, parse_angle

    if text is None or "," not in text:
        return text
    def value(item: str) -> float:
        try:
            return float(item)
        except ValueError:
            return parse_angle(item, what)

    try:
        return tuple(value(x.strip()) for x in text.split(","))
    except RobotFileError as e:
        raise ParamError(str(e)) from None


def run(args: argparse.Namespace) -> dict:
    """The JSON object of one run (params, analysis, metrics, cost, units); ParamError when refused."""
    from app.experiments.task_track.protocol import analyse, simulation
    from app.physics.robot import list_robots

    values = parse_set(args.set or [], PARAMS, PER_JOINT)
    for name in values:
        if args.scheme not in OWNERS.get(name, (args.scheme,)):
            raise ParamError(f"{name} belongs to the {', '.join(OWNERS[name])} scheme(s), not {args.scheme}")
    if args.joint_law is not None and args.scheme != "igm":
        raise ParamError(f"--joint-law belongs to the scheme igm; {args.scheme} closes its loop on x")
    feedback = args.scheme in FEEDBACK
    mode = args.mode or ("torque" if feedback else "voltage")
    if args.robot not in list_robots():
        raise ParamError(f"unknown robot {args.robot!r}; allowed: {', '.join(list_robots())}")
    t0 = time.perf_counter()
    a = analyse(load(args.robot, x_from=_numbers(args.x_from, "--from"), x_to=_numbers(args.x_to, "--to"),
                     scheme=args.scheme, path=args.path, joint_law=args.joint_law or "pd", mode=mode, aspect=args.aspect,
                     orientation=_numbers(args.orientation, "--orientation"), duration=args.duration, **values))
    t1 = time.perf_counter()
    s = simulation(a)
    t2 = time.perf_counter()
    exp, path, ref = a.exp, a.design.path, a.design.plan
    params = {"robot": exp.robot.name, "scheme": exp.scheme, "path": exp.path, "joint_law": exp.joint_law,
              "mode": exp.mode, "A": list(exp.x_from), "B": list(exp.x_to), "aspect": exp.aspect,
              "orientation_rpy": None if exp.orientation is None else list(exp.orientation),
              "controller_model": "the robot file's geometry with link 1 longer by l1_error (IGM only); "
                                  "the joint laws' dynamic model: the robot file's",
              "Kp": list(exp.Kp), "Kd": list(exp.Kd), "Ki": list(exp.Ki),
              "J_eff": [lp.J_eff for lp in a.design.loops], "B_eff": [lp.B_eff for lp in a.design.loops],
              "r": [lp.r for lp in a.design.loops], "duration": exp.duration}
    for name in ("T_move", "l1_error", "threshold", "period", "dt", "coulomb"):
        params[name] = getattr(exp, name)
    if feedback:
        params["controller_model"] = ("the tip measured through the robot file's geometry with link 1 longer by "
                                      "l1_error; the dynamic model (ĝ, M̂, V̂, Ĝ): the robot file's")
        for name in OWNERS:
            if exp.scheme in OWNERS[name] and name not in ("Ki", "l1_error"):
                v = getattr(exp, name)
                params[name] = list(v) if isinstance(v, tuple) else v
        if exp.scheme != "inverse-jacobian":
            for name in ("Kp", "Kd", "Ki"):
                del params[name]
    analysis = {"path_length": path.length, "peak_path_speed": 15 / 8 * path.length / exp.T_move,
                "q_start": ref.q[0].tolist(), "q_end": ref.q[-1].tolist(),
                "peak_reference_speed": a.peak_speed.tolist(), "joint_speed_limit": a.limit.tolist(),
                "speed_ratio": a.speed_ratio, "min_sigma_reference": a.sigma.least[0],
                "reference_warnings": a.warnings}
    return {"params": params, "analysis": analysis, "metrics": s.metrics,
            "cost": {"us_per_step": s.us_per_step, "plan_s": t1 - t0, "run_s": t2 - t1}, "units": UNITS}


def summary(out: dict) -> list[str]:
    p, an, m = out["params"], out["analysis"], out["metrics"]

    def row(xs):
        return "  ".join(f"{x:9.4g}" for x in xs)

    def vec(xs):
        return "(" + ", ".join(f"{x:.4g}" for x in xs) + ")"

    law = f"  joint_law={p['joint_law']}" if p["scheme"] == "igm" else ""
    lines = [f"task-track  robot={p['robot']}  scheme={p['scheme']}  path={p['path']}  aspect={p['aspect']!r}"
             f"{law}  mode={p['mode']}  l1_error={p['l1_error']:g} m",
             f"  A = {vec(p['A'])} m  →  B = {vec(p['B'])} m: {an['path_length']:.4g} m in {p['T_move']:g} s "
             f"(peak {an['peak_path_speed']:.3g} m/s)",
             "before simulating (q*(t), the controller's model):",
             f"  {'peak q̇* rad/s':<22}{row(an['peak_reference_speed'])}",
             f"  {'limit rad/s':<22}{row(an['joint_speed_limit'])}",
             f"  speed ratio {an['speed_ratio']:.3g}, least σ_min {an['min_sigma_reference']:.3g}, "
             f"{len(an['reference_warnings'])} warning(s)",
             f"simulated ({p['duration']:g} s, stable={m['stable']}, saturated={m['saturated']} "
             f"({100 * m['saturated_fraction']:.1f} % of the time)):",
             f"  max_path_error {m['max_path_error']:.4g} m, final_error {m['final_error']:.4g} m, "
             f"max_off_path {m['max_off_path']:.4g} m"
             + (f", max_orientation_error {m['max_orientation_error']:.4g} rad" if "max_orientation_error" in m else ""),
             f"  {'peak q̇ rad/s':<22}{row(m['peak_joint_speed']['simulated'])}",
             f"  {'max |q* − q| rad':<22}{row(m['max_joint_error'])}",
             f"  least σ_min {m['min_sigma']:.3g} (threshold {p['threshold']:g})"]
    for w in m["warnings"]:
        end = "the end" if w["t_end"] is None else f"{w['t_end']:.3f} s"
        lines.append(f"  warning: {w['kind']} singularity from {w['t']:.3f} s to {end}, σ_min {w['sigma_min']:.3g}")
    if "contact_force" in m:
        f = m["contact_force"]
        first = "never" if m["first_contact"] is None else f"first at {m['first_contact']:.3f} s"
        lines.append(f"  contact force: peak {f['peak']:.4g} N, final {f['final']:.4g} N, at rest predicted "
                     f"{f['predicted']:.4g} N; touched {m['contacts']} time(s), {first}")
    lines.append(f"  controller cost {out['cost']['us_per_step']:.3g} µs per step; plan {out['cost']['plan_s']:.2f} s, "
                 f"run {out['cost']['run_s']:.2f} s")
    return lines
