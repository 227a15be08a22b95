"""armlab command line: `armlab run EXPERIMENT …` (headless experiments), serve, lessons, shoot,
kinematics (app/kinematics_cli.py)."""
from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys

from app.params import ParamError


def _plain(x):
    """JSON-safe copy: numpy scalars/arrays to Python, non-finite floats to None."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if hasattr(x, "tolist"):
        return _plain(x.tolist())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def cmd_run(args: argparse.Namespace) -> int:
    from app.physics.robot import RobotFileError

    try:
        out = args.cli.run(args)
    except RobotFileError as e:
        print(f"armlab: error: {e}", file=sys.stderr)
        return 2
    if args.json:
        json.dump(_plain(out), sys.stdout, indent=2, allow_nan=False, ensure_ascii=False)
        print()
    else:
        print("\n".join(args.cli.summary(_plain(out))))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from app.experiments.registry import TYPES
    from app.kinematics_cli import add_kinematics_parser

    ap = argparse.ArgumentParser(prog="armlab", description="Interactive lab for feedback control of rigid robot manipulators")
    sub = ap.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run an experiment headless and print its numbers")
    experiments = run.add_subparsers(dest="experiment", required=True, metavar="EXPERIMENT",
                                     help=", ".join(TYPES))
    for etype in TYPES.values():
        one = experiments.add_parser(etype.name, help=etype.cli.HELP)
        etype.cli.add_arguments(one)
        one.set_defaults(func=cmd_run, cli=etype.cli)
    add_serve_parsers(sub)
    add_shoot_parser(sub)
    add_kinematics_parser(sub)
    return ap


# --- armlab serve | lessons (the web lab) ------------------------------------------------------
def cmd_serve(args: argparse.Namespace) -> int:
    from app.ui.join import code_for
    from app.ui.server import LabServer, PortInUse, Terminate

    signal.signal(signal.SIGTERM, _terminate(Terminate))   # `kill`, a service manager: drain, then stop
    _quiet_viser()
    try:
        code = code_for(args.host, args.open, args.join_code)
        lab = LabServer().start(args.lesson, host=args.host, port=args.port, join_code=code)
    except ValueError as e:                           # LessonError, a malformed --join-code
        print(f"armlab: error: {e}", file=sys.stderr)
        return 2
    except PortInUse as e:
        print(f"armlab: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:                         # stopped while starting (its workers follow)
        return 0
    n = len(lab.lessons)
    try:
        print(f"armlab: serving {n} lesson{'s' * (n != 1)} on {lab.url} (Ctrl+C stops)", flush=True)
        if lab.join_code is not None:
            print(f"  join code {lab.join_code}: give the class {_class_url(lab)}", flush=True)
        elif args.host not in ("127.0.0.1", "::1", "localhost"):
            print("  no join code (--open): anyone who reaches this address gets a session", flush=True)
        for le in lab.lessons.values():
            print(f"  {le.chapter:<7} {le.id:<18} {le.title}", flush=True)
    except KeyboardInterrupt:                         # stopped while it was saying so
        lab.stop()
        return 0
    lab.wait(grace=args.grace, say=lambda text: print(text, flush=True))
    return 0


def _class_url(lab) -> str:
    """The join URL with this machine's address on the class's network in place of 0.0.0.0."""
    import socket

    url = lab.join_url
    if lab.host in ("0.0.0.0", "::", ""):
        try:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
                s.connect(("192.0.2.1", 9))           # no packet is sent: the route picks the interface
                url = url.replace("127.0.0.1", s.getsockname()[0], 1)
        except OSError:
            pass
    return url


def _quiet_viser() -> None:
    """viser prints its own banner and "Server stopped" through rich's global console; the
    URL is ours to print (with the lessons), so a newcomer's screen shows only that."""
    import rich

    rich.get_console().quiet = True


def _terminate(exc):
    def handler(signum, frame) -> None:
        raise exc
    return handler


def cmd_lessons(args: argparse.Namespace) -> int:
    from app.lessons import LessonError, load_lessons

    try:
        lessons = load_lessons()
    except LessonError as e:
        print(f"armlab: error: {e}", file=sys.stderr)
        return 2
    if args.json:
        json.dump([{"id": le.id, "chapter": le.chapter, "title": le.title, "robot": le.robot,
                    "joint": le.scenario.joint, "controller": le.scenario.controller,
                    "sliders": [s.name for s in le.sliders], "views": list(le.views),
                    "exercises": len(le.exercises), "file": str(le.source)} for le in lessons.values()],
                  sys.stdout, indent=2, ensure_ascii=False)
        print()
        return 0
    for le in lessons.values():
        print(f"{le.id:<24}{le.chapter:<8}{le.title}")
        print(f"{'':<32}{le.robot} joint {le.scenario.joint}, {le.scenario.controller}; "
              f"sliders {', '.join(s.name for s in le.sliders)}; {len(le.exercises)} exercises")
    return 0


def add_serve_parsers(sub) -> None:
    serve = sub.add_parser("serve", help="serve the lessons to browsers (one live session each)")
    serve.add_argument("--lesson", metavar="ID", help="the lesson a new browser opens (see `armlab lessons`)")
    serve.add_argument("--host", default="127.0.0.1",
                       help="interface to listen on (default 127.0.0.1; 0.0.0.0 = every network: a join code is asked)")
    serve.add_argument("--port", type=int, default=8080, help="TCP port (refused if taken)")
    serve.add_argument("--join-code", metavar="CODE", default=os.environ.get("ARMLAB_JOIN_CODE"),
                       help="beyond loopback: the class's join code (default: $ARMLAB_JOIN_CODE, else a new one, "
                            "printed; replicas behind one proxy share one)")
    serve.add_argument("--open", action="store_true",
                       help="beyond loopback: ask no join code (anyone who reaches the address gets a session)")
    serve.add_argument("--grace", type=float, default=25.0, metavar="SECONDS",
                       help="on SIGTERM: take no new students and let the connected ones finish for up to this "
                            "long (default 25; Ctrl+C stops at once)")
    serve.set_defaults(func=cmd_serve)
    lessons = sub.add_parser("lessons", help="list the lesson files (checked as the server would)")
    lessons.add_argument("--json", action="store_true", help="print one JSON list")
    lessons.set_defaults(func=cmd_lessons)


# --- armlab shoot (screenshots in headless Chromium) ---------------------------------------------
def cmd_shoot(args: argparse.Namespace) -> int:
    from app.lessons import LessonError
    from app.headless.shoot import shoot

    try:
        paths = shoot(args.lesson, all_lessons=args.all, out_dir=args.out, sets=args.set or [])
    except (LessonError, FileNotFoundError) as e:
        print(f"armlab: error: {e}", file=sys.stderr)
        return 2
    for path in paths:
        print(path, flush=True)
    return 0


def add_shoot_parser(sub) -> None:
    shoot = sub.add_parser("shoot", help="screenshot lessons in headless Chromium (1280×800 PNG each)")
    which = shoot.add_mutually_exclusive_group()
    which.add_argument("--lesson", metavar="ID", help="the lesson to shoot (default: the first)")
    which.add_argument("--all", action="store_true", help="every lesson")
    shoot.add_argument("--out", default="shots", metavar="DIR", help="directory for <lesson-id>.png (default shots/)")
    shoot.add_argument("--set", action="append", metavar="NAME=VALUE",
                       help="a slider of the lesson, SI value (e.g. Kp=30); repeatable")
    shoot.set_defaults(func=cmd_shoot)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if getattr(args, "duration", None) is not None and not (0 < args.duration <= 60):
        print("armlab: error: --duration must be in 0 … 60 s", file=sys.stderr)
        return 2
    try:
        return args.func(args)
    except ParamError as e:
        print(f"armlab: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
