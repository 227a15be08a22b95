"""Loading lessons/*.md: every field of the front matter checked against the experiment type, the
robot and the views, the math converted to MathML; a malformed file refused with its line and field."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from app import LESSONS_DIR
from app.experiments.registry import TYPES
from app.lessons.model import (ACTIONS, HOLDABLE, VIEW_NAMES, Answer, Check, Choice, Exercise, Lesson, LessonError,
                               Scenario, Slider, chapter_key)
from app.lessons.yamldoc import _Doc, _keys, _number, _show, _split, _text, _yaml_error
from app.mathml import MathError, markdown_with_mathml

_LESSON_KEYS = {"id": True, "chapter": True, "title": True, "robot": True, "scenario": True,
                "sliders": True, "views": True, "exercises": False, "choices": False,
                "actions": False, "hold": False}
_SCENARIO_KEYS = {"experiment": True, "joint": True, "controller": True, "duration": False, "fixed": False,
                  "reference": False, "target_pose": False, "start_pose": False, "joints": False}
_SLIDER_KEYS = {"name": True, "symbol": True, "unit": True, "min": True, "max": True, "step": True,
                "initial": True, "group": False, "scale": False}
_CHOICE_KEYS = {"name": True, "label": True, "options": True, "initial": True, "group": False, "labels": False}
_EXERCISE_KEYS = {"question": True, "check": False, "answer": False, "given": False}
_CHECK_KEYS = {"quantity": True, "target": False, "tol": False, "min": False, "max": False}
_ANSWER_KEYS = {"quantity": True, "label": True, "tol": False, "rel": False}
_ID_RE = re.compile(r"^[a-z0-9][a-z0-9-]{0,63}$")
_CHAPTER_RE = re.compile(r"^(I|II|III)(\.\d+){0,3}$")



def _param(doc: _Doc, name: Any, path: str) -> str:
    params = doc.etype.params
    if name not in params:
        raise doc.error(path, f"unknown parameter {name!r} of {doc.etype.name} (allowed: {', '.join(params)})")
    return name


def _in_spec(doc: _Doc, name: str, value: float, path: str) -> float:
    spec = doc.etype.params[name]
    if not spec.lo <= value <= spec.hi:
        raise doc.error(path, f"{value:g} is outside the range of {name}: {spec.lo:g} … {spec.hi:g} "
                              f"{spec.unit}".rstrip())
    return value


def _math(doc: _Doc, text: str, path: str) -> str:
    try:
        return markdown_with_mathml(text)
    except MathError as exc:
        raise doc.error(path, str(exc)) from None


def _scenario(doc: _Doc, raw: Any, robot_name: str) -> Scenario:
    from app.physics.robot import load_robot

    s = _keys(doc, raw, "scenario", _SCENARIO_KEYS)
    if s["experiment"] not in TYPES:
        raise doc.error("scenario.experiment", f"unknown experiment {s['experiment']!r} "
                                               f"(allowed: {', '.join(TYPES)})")
    doc.etype = TYPES[s["experiment"]]
    if s["controller"] not in doc.etype.controllers:
        raise doc.error("scenario.controller", f"unknown controller {s['controller']!r} "
                                               f"(allowed: {', '.join(doc.etype.controllers)})")
    robot = load_robot(robot_name)
    joint = s["joint"]
    if isinstance(joint, bool) or not isinstance(joint, int) or not 1 <= joint <= robot.nq:
        raise doc.error("scenario.joint", f"must be a joint number 1 … {robot.nq} of {robot.name}, "
                                          f"got {joint!r}")
    duration = _number(doc, s.get("duration", 1.0), "scenario.duration")
    if not 0 < duration <= 10:
        raise doc.error("scenario.duration", f"must be in 0 … 10 s, got {duration:g}")
    fixed = s.get("fixed") or {}
    if not isinstance(fixed, dict):
        raise doc.error("scenario.fixed", "must be a mapping of parameter: value")
    pairs = []
    for name, value in fixed.items():
        path = f"scenario.fixed.{name}"
        if name in doc.etype.choices:
            if value not in doc.etype.choices[name]:
                raise doc.error(path, f"{value!r} is not a value of {name} "
                                      f"(allowed: {', '.join(doc.etype.choices[name])})")
            pairs.append((name, value))
            continue
        _param(doc, name, path)
        if isinstance(value, list) and value:    # one value per joint (joint-track's per-joint parameters)
            pairs.append((name, tuple(_in_spec(doc, name, _number(doc, v, f"{path}[{i}]"), path)
                                      for i, v in enumerate(value))))
            continue
        pairs.append((name, _in_spec(doc, name, _number(doc, value, path), path)))
    reference = s.get("reference", doc.etype.references[0])
    if reference not in doc.etype.references:
        raise doc.error("scenario.reference", f"unknown reference {reference!r} "
                                              f"(allowed: {', '.join(doc.etype.references)})")
    pose = s.get("target_pose")
    if doc.etype.name == "joint-step":
        if s.get("start_pose") is not None:
            raise doc.error("scenario.start_pose", "joint-step starts at the robot's home pose")
        if (reference == "pose") != (pose is not None) or (pose is not None and pose not in robot.poses):
            raise doc.error("scenario.target_pose", f"reference 'pose' needs target_pose, one of the poses of "
                                                    f"{robot.name}: {', '.join(robot.poses)} (and only it); got {pose!r}")
    else:
        pose = _pose(doc, pose, "scenario.target_pose", robot, point=doc.etype.name in ("task-track", "arm-pose"))
    start = _pose(doc, s.get("start_pose"), "scenario.start_pose", robot, point=doc.etype.name == "task-track")
    joints = s.get("joints") or []
    if not isinstance(joints, list) or any(isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= robot.nq
                                           for j in joints) or len(set(joints)) != len(joints):
        raise doc.error("scenario.joints", f"must be a list of distinct joint numbers 1 … {robot.nq}, got {joints!r}")
    return Scenario(s["experiment"], joint, s["controller"], duration, tuple(pairs), reference, pose, start,
                    tuple(joints))


def _pose(doc: _Doc, value: Any, path: str, robot, point: bool = False) -> str | tuple[float, ...] | None:
    """A pose of a scenario: a pose name of the robot file, or nq joint values within the limits
    (point=True: a pose name, or a point x, y, z in m, world frame — task-track's A and B,
    arm-pose's target B)."""
    if value is None or (isinstance(value, str) and value in robot.poses):
        return value
    if point:
        if isinstance(value, list) and len(value) == 3:
            return tuple(_number(doc, x, f"{path}[{k}]") for k, x in enumerate(value))
        raise doc.error(path, f"must be a pose of {robot.name} ({', '.join(robot.poses)}) or a point "
                              f"[x, y, z] in m (world), got {value!r}")
    if isinstance(value, list) and len(value) == robot.nq:
        q = tuple(_number(doc, x, f"{path}[{k}]") for k, x in enumerate(value))
        for k, x in enumerate(q):
            if not robot.q_lower[k] - 1e-6 <= x <= robot.q_upper[k] + 1e-6:
                raise doc.error(f"{path}[{k}]", f"joint {k + 1} = {x:g} rad is beyond its limits "
                                                f"{robot.q_lower[k]:g} … {robot.q_upper[k]:g} rad")
        return q
    raise doc.error(path, f"must be a pose of {robot.name} ({', '.join(robot.poses)}) or a list of "
                          f"{robot.nq} joint values in rad, got {value!r}")


def _slider(doc: _Doc, raw: Any, i: int) -> Slider:
    path = f"sliders[{i}]"
    s = _keys(doc, raw, path, _SLIDER_KEYS)
    name = _param(doc, s["name"], f"{path}.name")
    lo, hi, step, initial = (_number(doc, s[k], f"{path}.{k}") for k in ("min", "max", "step", "initial"))
    scale = _number(doc, s.get("scale", 1.0), f"{path}.scale")
    for key, value in (("min", lo), ("max", hi)):
        _in_spec(doc, name, value, f"{path}.{key}")
    if not lo < hi:
        raise doc.error(f"{path}.max", f"must be above min = {lo:g}, got {hi:g}")
    if not 0 < step <= hi - lo:
        raise doc.error(f"{path}.step", f"must be in 0 … max − min = {hi - lo:g}, got {step:g}")
    if not lo <= initial <= hi:
        raise doc.error(f"{path}.initial", f"{initial:g} is outside min … max = {lo:g} … {hi:g}")
    if not scale > 0:
        raise doc.error(f"{path}.scale", f"must be > 0, got {scale:g}")
    unit = s["unit"]
    if not isinstance(unit, str):
        raise doc.error(f"{path}.unit", f"must be a text (\"\" for none), got {unit!r}")
    group = _text(doc, s.get("group", "Parameters"), f"{path}.group")
    return Slider(name, _text(doc, s["symbol"], f"{path}.symbol"), unit.strip(), lo, hi, step, initial,
                  group, scale)


def _choice(doc: _Doc, raw: Any, i: int) -> Choice:
    path = f"choices[{i}]"
    c = _keys(doc, raw, path, _CHOICE_KEYS)
    name = c["name"]
    choices = doc.etype.choices
    if name not in choices:
        raise doc.error(f"{path}.name", f"unknown choice {name!r} (allowed: {', '.join(choices)})")
    options = c["options"]
    if not isinstance(options, list) or not options:
        raise doc.error(f"{path}.options", "must be a non-empty list")
    for j, o in enumerate(options):
        if o not in choices[name] or options.index(o) != j:
            raise doc.error(f"{path}.options[{j}]", f"{o!r} is not a value of {name} or is given twice "
                                                     f"(allowed: {', '.join(choices[name])})")
    if c["initial"] not in options:
        raise doc.error(f"{path}.initial", f"must be one of the options {', '.join(options)}, got {c['initial']!r}")
    group = _text(doc, c.get("group", "Parameters"), f"{path}.group")
    known = doc.etype.choice_labels.get(name, {})
    labels = c.get("labels", [known.get(o, o) for o in options])
    if not isinstance(labels, list) or len(labels) != len(options):
        raise doc.error(f"{path}.labels", f"must be a list of {len(options)} texts, one per option")
    labels = [_text(doc, t, f"{path}.labels[{j}]") for j, t in enumerate(labels)]
    if len(set(labels)) != len(labels):
        raise doc.error(f"{path}.labels", "must be different from each other")
    return Choice(name, _text(doc, c["label"], f"{path}.label"), tuple(options), c["initial"], group, tuple(labels))


def _quantity(doc: _Doc, name: Any, path: str) -> str:
    quantities = doc.etype.quantities
    if name not in quantities:
        raise doc.error(path, f"unknown quantity {name!r} of {doc.etype.name} (allowed: {', '.join(quantities)})")
    return name


def _check(doc: _Doc, raw: Any, path: str) -> Check:
    c = _keys(doc, raw, path, _CHECK_KEYS)
    quantity = _quantity(doc, c["quantity"], f"{path}.quantity")
    values = {k: _number(doc, c[k], f"{path}.{k}") for k in ("target", "tol", "min", "max") if k in c}
    if ("target" in values) != ("tol" in values):
        raise doc.error(path, "give target and tol together")
    if "target" in values and ("min" in values or "max" in values):
        raise doc.error(path, "give either target + tol or min/max, not both")
    if not values:
        raise doc.error(path, "give target + tol, or min and/or max")
    if "tol" in values and not values["tol"] > 0:
        raise doc.error(f"{path}.tol", f"must be > 0, got {values['tol']:g}")
    if "min" in values and "max" in values and not values["min"] < values["max"]:
        raise doc.error(f"{path}.max", f"must be above min = {values['min']:g}, got {values['max']:g}")
    return Check(quantity, **values)


def _checks(doc: _Doc, raw: Any, path: str) -> tuple[Check, ...]:
    """check: one condition (a mapping) or a list of conditions that must all hold."""
    if isinstance(raw, list):
        if not raw:
            raise doc.error(path, "must be a condition {quantity: …} or a non-empty list of them")
        return tuple(_check(doc, c, f"{path}[{j}]") for j, c in enumerate(raw))
    return (_check(doc, raw, path),)


def _answer(doc: _Doc, raw: Any, path: str) -> Answer:
    a = _keys(doc, raw, path, _ANSWER_KEYS)
    quantity = _quantity(doc, a["quantity"], f"{path}.quantity")
    if ("tol" in a) == ("rel" in a):
        raise doc.error(path, "give tol (absolute, in the quantity's unit) or rel (a fraction of the value), one of them")
    key = "tol" if "tol" in a else "rel"
    bound = _number(doc, a[key], f"{path}.{key}")
    if not bound > 0 or (key == "rel" and not bound < 1):
        raise doc.error(f"{path}.{key}", f"must be > 0{' and < 1' if key == 'rel' else ''}, got {bound:g}")
    return Answer(quantity, _text(doc, a["label"], f"{path}.label"), **{key: bound})


def _exercise(doc: _Doc, raw: Any, i: int, sliders: dict[str, Slider], choices: dict[str, Choice]) -> Exercise:
    path = f"exercises[{i}]"
    e = _keys(doc, raw, path, _EXERCISE_KEYS)
    question = _math(doc, _text(doc, e["question"], f"{path}.question"), f"{path}.question")
    if "check" not in e and "answer" not in e:
        raise doc.error(path, "give a check (conditions on the run), an answer (a number the student types), or both")
    checks = _checks(doc, e["check"], f"{path}.check") if "check" in e else ()
    answer = _answer(doc, e["answer"], f"{path}.answer") if "answer" in e else None
    given = e.get("given") or {}
    if not isinstance(given, dict):
        raise doc.error(f"{path}.given", "must be a mapping of slider name: value")
    pairs = []
    for name, value in given.items():
        gpath = f"{path}.given.{name}"
        if name in choices:
            if value not in choices[name].options:
                raise doc.error(gpath, f"{value!r} is not an option of the choice {name!r} "
                                       f"({', '.join(choices[name].options)})")
            pairs.append((name, value))
            continue
        if name not in sliders:
            raise doc.error(gpath, f"no slider {name!r} in this lesson (sliders: {', '.join(sliders)})")
        v = _number(doc, value, gpath)
        if not sliders[name].min <= v <= sliders[name].max:
            raise doc.error(gpath, f"{v:g} is outside the slider's range "
                                   f"{sliders[name].min:g} … {sliders[name].max:g}")
        pairs.append((name, v))
    return Exercise(question, checks, tuple(pairs), answer)


def load_lesson(path: Path) -> Lesson:
    """One lesson file, fully checked (robot, joint, ranges, views, math). Raises LessonError."""
    from app.physics.robot import RobotFileError, list_robots

    path = Path(path)
    where = _show(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise LessonError(f"{where}:1: field '(file)': cannot be read: {exc}") from None
    front, body, body_line = _split(text, where)
    doc = _Doc(where, first_line=2)
    try:
        node = yaml.compose(front, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        raise _yaml_error(exc, front, where) from None
    if node is None:
        raise LessonError(f"{where}:2: field '(front matter)': empty")
    raw = _keys(doc, doc.plain(node, ""), "", _LESSON_KEYS)

    lesson_id = raw["id"]
    if not isinstance(lesson_id, str) or not _ID_RE.match(lesson_id):
        raise doc.error("id", f"must be lower-case letters, digits and '-', got {lesson_id!r}")
    if lesson_id != path.stem:
        raise doc.error("id", f"must be the file's name '{path.stem}' (lessons are found by id), "
                              f"got {lesson_id!r}")
    chapter = raw["chapter"]
    if not isinstance(chapter, str) or not _CHAPTER_RE.match(chapter):
        raise doc.error("chapter", f"must be the course's numbering like \"I.2.2\" (quoted), got {chapter!r}")
    title = _text(doc, raw["title"], "title")
    if raw["robot"] not in list_robots():
        raise doc.error("robot", f"unknown robot {raw['robot']!r} (robots: {', '.join(list_robots())})")
    try:
        scenario = _scenario(doc, raw["scenario"], raw["robot"])
    except RobotFileError as exc:
        raise doc.error("robot", str(exc)) from None

    if not isinstance(raw["sliders"], list) or not raw["sliders"]:
        raise doc.error("sliders", "must be a list of at least one slider")
    sliders = tuple(_slider(doc, s, i) for i, s in enumerate(raw["sliders"]))
    names = [s.name for s in sliders]
    for i, s in enumerate(sliders):
        if names.index(s.name) != i:
            raise doc.error(f"sliders[{i}].name", f"slider {s.name!r} is given twice")
        if s.name in dict(scenario.fixed):
            raise doc.error(f"sliders[{i}].name", f"{s.name!r} is also fixed in scenario.fixed")
    if not scenario.controller.startswith("pid") and "Ki" in names:
        raise doc.error(f"sliders[{names.index('Ki')}].name", "Ki needs a PID controller (scenario.controller)")

    views = raw["views"]
    if not isinstance(views, list) or not views:
        raise doc.error("views", f"must be a list of views among {', '.join(VIEW_NAMES)}")
    for i, v in enumerate(views):
        if v not in VIEW_NAMES:
            raise doc.error(f"views[{i}]", f"unknown view {v!r} (allowed: {', '.join(VIEW_NAMES)})")
        if views.index(v) != i:
            raise doc.error(f"views[{i}]", f"view {v!r} is given twice")

    raw_ch = raw.get("choices") or []
    if not isinstance(raw_ch, list):
        raise doc.error("choices", "must be a list")
    choices = tuple(_choice(doc, c, i) for i, c in enumerate(raw_ch))
    for i, c in enumerate(choices):
        if [x.name for x in choices].index(c.name) != i or c.name in dict(scenario.fixed):
            raise doc.error(f"choices[{i}].name", f"{c.name!r} is given twice")

    actions, hold = _actions_and_hold(doc, raw, views, {s.name for s in sliders})
    raw_ex = raw.get("exercises") or []
    if not isinstance(raw_ex, list):
        raise doc.error("exercises", "must be a list")
    by_name = {s.name: s for s in sliders}
    exercises = tuple(_exercise(doc, e, i, by_name, {c.name: c for c in choices}) for i, e in enumerate(raw_ex))
    if exercises and "exercise" not in views:
        raise doc.error("views", "the lesson has exercises: add the view 'exercise'")

    try:
        body_md = markdown_with_mathml(body)
    except MathError as exc:
        line = body_line + body.count("\n", 0, exc.offset)
        raise LessonError(f"{where}:{line}: field 'body': {exc}") from None
    return Lesson(lesson_id, chapter, title, raw["robot"], scenario, sliders, tuple(views), exercises,
                  body_md, path, choices, actions, hold)


def _actions_and_hold(doc: _Doc, raw: dict, views: list, sliders: set) -> tuple[tuple, tuple]:
    actions = raw.get("actions") or []
    if not isinstance(actions, list):
        raise doc.error("actions", f"must be a list of actions among {', '.join(ACTIONS)}")
    for i, name in enumerate(actions):
        if name not in ACTIONS or actions.index(name) != i:
            raise doc.error(f"actions[{i}]", f"unknown or repeated action {name!r} (allowed: {', '.join(ACTIONS)})")
        missing = [s for s in ACTIONS[name] if s not in sliders]
        if missing:
            raise doc.error(f"actions[{i}]", f"{name!r} sets the slider(s) {', '.join(missing)}: add them")
    if actions and "actions" not in views:
        raise doc.error("views", "the lesson has actions: add the view 'actions'")
    hold = raw.get("hold") or {}
    if not isinstance(hold, dict):
        raise doc.error("hold", "must be a mapping view: {gain: value}")
    out = []
    for view, gains in hold.items():
        if view not in HOLDABLE or view not in views:
            raise doc.error(f"hold.{view}", f"must be one of the lesson's views among {', '.join(HOLDABLE)}")
        if not isinstance(gains, dict) or not gains:
            raise doc.error(f"hold.{view}", "must be a mapping gain: value")
        for g, v in gains.items():
            if g not in HOLDABLE[view]:
                raise doc.error(f"hold.{view}.{g}", f"{view} may hold {', '.join(HOLDABLE[view])}, not {g!r}")
            _in_spec(doc, g, _number(doc, v, f"hold.{view}.{g}"), f"hold.{view}.{g}")
        out.append((view, tuple((g, float(v)) for g, v in gains.items())))
    return tuple(actions), tuple(out)


def load_lessons(directory: Path = LESSONS_DIR) -> dict[str, Lesson]:
    """Every lessons/*.md, in the course's order (chapter, then id). Raises LessonError on the
    first malformed file (so the server does not start with a broken lesson)."""
    directory = Path(directory)
    files = sorted(directory.glob("*.md"))
    if not files:
        raise LessonError(f"{_show(directory)}:0: field '(directory)': no lesson files (*.md)")
    lessons = [load_lesson(p) for p in files]
    lessons.sort(key=lambda le: (chapter_key(le.chapter), le.id))
    return {le.id: le for le in lessons}
