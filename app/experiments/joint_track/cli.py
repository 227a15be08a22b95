"""`armlab run joint-track …`: its options, the run, and the lines printed without --json."""
from __future__ import annotations

import argparse

from app.experiments.joint_track.design import resolve
from app.experiments.joint_track.simulate import run_job
from app.experiments.joint_track.spec import CONTROLLERS, MODES, MOTIONS, PARAMS, PER_JOINT, load
from app.params import ParamError, parse_assignments

HELP = "the whole arm follows a joint-space motion (quintic or sine), every joint under its controller"

UNITS = {
    "errors": "e = q* − q at the link, rad (max |e|, rms e, final e signed), one value per joint",
    "peak_torque": "link torque delivered by the drive, N·m, per joint",
    "peak_voltage": "armature voltage, V, per joint (voltage mode)",
    "gains": "voltage mode: motor side, Kp V/rad, Kd V·s/rad, Ki V/(rad·s); "
             "torque mode: at the link, Kp N·m/rad, Kd N·m·s/rad, Ki N·m/(rad·s)",
    "poses": "rad at the link", "J_eff": "kg·m², motor side (worst case)", "B_eff": "N·m·s/rad, motor side",
    "times": "s", "payload": "kg", "us_per_step": "µs of wall clock per control step (this machine)",
    "outer_loop": "feedback-linearization: Kp = wn² in 1/s², Kd = 2·zeta·wn in 1/s (gains on the joint "
                  "accelerations); sliding-mode: no Kp, Kd (lambda 1/s, K N·m, phi rad/s, eta rad/s²)",
    "sign_changes": "per joint, how often per second the command turns back (its increments change sign)",
    "control_tv": "per joint, total variation Σ|Δu| of the command per second (N·m/s torque mode, V/s voltage)",
    "error_envelope": "for each second of the run, the largest |e| of each joint, rad",
    "V": "J (kg·m²/s²): V = ½ q̇ᵀD(q)q̇ + ½ εᵀKpε (+ U(q) for pd), over the hold after the move",
    "estimates": "adaptive laws: the base parameters (combinations the motion can tell apart; kg, kg·m, kg·m², "
                 "N·m·s/rad), names, true (the simulated arm's), initial (the model's), final",
    "sliding": "s = ė + Λe (rad/s): s_max, layer_bound φ/Λ (rad), reached_at (s), error_after_reach (rad), "
               "model_error and K_needed (N·m) per joint",
}
OWNERS = {"wn": ("feedback-linearization", "adaptive-rls", "gain-scheduled"),
          "zeta": ("feedback-linearization", "adaptive-rls", "gain-scheduled"),
          "lambda": ("sliding-mode", "adaptive-slotine-li"), "K": ("sliding-mode",), "eta": ("sliding-mode",),
          "bound": ("sliding-mode",),
          "phi": ("sliding-mode",), "gamma": ("adaptive-slotine-li",), "forgetting": ("adaptive-rls",),
          "schedule": ("gain-scheduled",), "lut": ("computed-torque",), "gravity_only": ("computed-torque",)}


def add_arguments(run: argparse.ArgumentParser) -> None:
    run.add_argument("--robot", default="puma560")
    run.add_argument("--controller", default="pd", choices=list(CONTROLLERS))
    run.add_argument("--mode", default="voltage", choices=list(MODES))
    run.add_argument("--motion", default="quintic", choices=list(MOTIONS))
    run.add_argument("--from", dest="q_from", metavar="POSE",
                     help="start pose (sine: its centre): a named pose or comma-separated rad; default home")
    run.add_argument("--to", dest="q_to", metavar="POSE", help="target pose of the quintic (PUMA default qs)")
    run.add_argument("--set", action="append", metavar="NAME=VALUE",
                     help=", ".join(PARAMS) + f" ({', '.join(PER_JOINT)}: one value or comma-separated per joint)")
    run.add_argument("--duration", type=float, default=1.0,
                     help="quintic: seconds simulated after the move ends; sine: seconds simulated in total")
    run.add_argument("--json", action="store_true", help="print one JSON object")


def parse_set(items: list[str], params=PARAMS, per_joint=PER_JOINT) -> dict:
    """--set values: per-joint names take comma-separated lists, the rest plain floats."""
    plain, out = [], {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if sep and name in per_joint and "," in text:
            try:
                vals = tuple(float(x) for x in text.split(","))
            except ValueError:
                raise ParamError(f"{name} must be numbers separated by commas, got {text.strip()!r}") from None
            out[name] = tuple(params[name].check(v) for v in vals)
        else:
            plain.append(item)
    out.update(parse_assignments(plain, params))
    return out


def _pose_arg(text):
    if text is None or "," not in text and not _is_number(text):
        return text
    try:
        return tuple(float(x) for x in text.split(","))
    except ValueError:
        raise ParamError(f"a pose is a pose name or comma-separated joint values in rad, got {text!r}") from None


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def run(args: argparse.Namespace) -> dict:
    """The JSON object of one run (params, metrics, cost, units); ParamError when refused."""
    from app.physics.robot import list_robots

    values = parse_set(args.set or [])
    if args.robot not in list_robots():
        raise ParamError(f"unknown robot {args.robot!r}; allowed: {', '.join(list_robots())}")
    for name in values:
        if name in OWNERS and args.controller not in OWNERS[name]:
            raise ParamError(f"{name} belongs to the {', '.join(OWNERS[name])} controller, not {args.controller}")
    if "lut" in values:
        values["lut"] = values["lut"] if values["lut"] != int(values["lut"]) else int(values["lut"])
    exp = load(args.robot, controller=args.controller, mode=args.mode, motion=args.motion,
               q_from=_pose_arg(args.q_from), q_to=_pose_arg(args.q_to), duration=args.duration, **values)
    exp, loops = resolve(exp)
    _, m, us = run_job(exp, loops)
    params = {"robot": exp.robot.name, "controller": exp.controller, "mode": exp.mode, "motion": exp.motion,
              "controller_model": "the robot file's nominal robot", "q_from": list(exp.q_from),
              "q_to": None if exp.q_to is None else list(exp.q_to),
              "Kp": list(exp.Kp), "Kd": list(exp.Kd), "Ki": list(exp.Ki),
              "J_eff": [lp.J_eff for lp in loops], "B_eff": [lp.B_eff for lp in loops], "r": [lp.r for lp in loops],
              "duration": exp.duration, "simulated": exp.duration + (exp.T_move if exp.motion == "quintic" else 0.0)}
    if any(exp.start_error):
        params["start_error"] = list(exp.start_error)
    for name in ("T_move", "payload", "mass_scale", "lut", "gravity_only", "ff_j_scale", "period", "dt", "coulomb"):
        params[name] = getattr(exp, name)
    if exp.motion == "sine":
        params.update(amplitude=list(exp.amplitude), frequency=list(exp.frequency))
    if exp.controller in ("feedback-linearization", "adaptive-rls", "gain-scheduled"):
        params.update(wn=list(exp.wn), zeta=list(exp.zeta))
    if exp.controller == "adaptive-slotine-li":
        params.update({"lambda": list(exp.lam), "gamma": exp.gamma, "K_D": params.pop("Kd")})
        del params["Kp"], params["Ki"]
    if exp.controller == "adaptive-rls":
        params["forgetting"] = exp.forgetting
    if exp.controller == "gain-scheduled":
        params.update(schedule=exp.schedule, gains_at="the start pose (they follow J_eff(q) when schedule = 1)")
    if exp.motion == "sine" and any(exp.amplitude2):
        params.update(amplitude2=list(exp.amplitude2), frequency2=list(exp.frequency2))
    if exp.controller == "sliding-mode":
        params.update({"lambda": list(exp.lam), "K": list(exp.K), "phi": list(exp.phi), "eta": exp.eta,
                       "bound": exp.bound})
        for name in ("Kp", "Kd", "Ki"):
            del params[name]
    out = {"params": params, "metrics": m, "cost": {"us_per_step": us}, "units": UNITS}
    if "estimates" in m:
        est = m.pop("estimates")
        est.pop("history")
        out["estimates"] = est
    return out


def summary(out: dict) -> list[str]:
    p, m = out["params"], out["metrics"]

    def row(xs):
        return "  ".join(f"{x:10.4g}" for x in xs)

    lines = [f"joint-track  robot={p['robot']}  controller={p['controller']}  mode={p['mode']}  motion={p['motion']}"
             f"  payload={p['payload']:g} kg  mass_scale={p['mass_scale']:g}"]
    for key in ("Kp", "Kd", "K_D", "wn", "zeta", "lambda", "K", "phi"):
        if key in p:
            lines.append(f"  {key:<14}{row(p[key])}")
    if p["controller"] == "pid":
        lines.append(f"  {'Ki':<14}{row(p['Ki'])}")
    lines.append(f"simulated ({p['simulated']:g} s, stable={m['stable']}, saturated={m['saturated']}):")
    for key in ("max_error", "rms_error", "final_error", "peak_torque", "peak_voltage", "sign_changes", "control_tv",
                "K_needed", "error_after_reach"):
        if key in m:
            lines.append(f"  {key:<14}{row(m[key])}")
    if "estimates" in out:
        e = out["estimates"]
        lines.append(f"  estimates ({len(e['names'])} base parameters): {'name':<28}{'true':>10}{'initial':>10}{'final':>10}")
        lines += [f"    {n:<52}{t:10.4g}{i:10.4g}{f:10.4g}" for n, t, i, f in zip(e["names"], e["true"], e["initial"],
                                                                              e["final"])]
    lines.append(f"  controller cost {out['cost']['us_per_step']:.3g} µs per step")
    return lines
