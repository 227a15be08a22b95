"""`armlab shoot`: refusals before any browser starts (exit 2, the allowed names or range), and
one real shot with a --set value (a 1280×800 PNG, the path printed, exit 0)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from app.cli import main
from app.lessons import load_lessons
from app.headless import browser as B

ROOT = Path(__file__).resolve().parents[2]
LESSONS = load_lessons()
FIRST = next(iter(LESSONS.values()))


@pytest.mark.parametrize("args, says", [
    (["--set", "Nope=1"], f"lesson {FIRST.id}: unknown parameter 'Nope'; allowed: "),
    (["--set", f"{FIRST.sliders[0].name}=1e9"], "out of range: allowed"),
    (["--set", f"{FIRST.sliders[0].name}=abc"], "must be a number"),
    (["--set", "Kp"], "expected NAME=VALUE"),
    (["--lesson", "no-such-lesson"], "unknown lesson 'no-such-lesson'; lessons: "),
])
def test_shoot_refuses_bad_arguments(capsys, tmp_path, args, says):
    lesson = [] if "--lesson" in args else ["--lesson", FIRST.id]
    assert main(["shoot", "--out", str(tmp_path), *lesson, *args]) == 2
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err, err
    assert not list(tmp_path.iterdir()), "nothing is written when the arguments are refused"


def test_shoot_writes_one_png_with_a_value_set(tmp_path, chromium):
    spec = FIRST.sliders[0]
    value = spec.min if spec.initial != spec.min else spec.max      # differs from the initial value
    out = tmp_path / "shots"
    proc = subprocess.run([sys.executable, "-m", "app.cli", "shoot", "--lesson", FIRST.id, "--out", str(out),
                           "--set", f"{spec.name}={value!r}"],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    png = out / f"{FIRST.id}.png"
    assert str(png) in proc.stdout.splitlines()
    img = np.asarray(iio.imread(png))[..., :3]
    assert img.shape == (B.VIEWPORT["height"], B.VIEWPORT["width"], 3)
    assert B.drawn_fraction(img) > 0.05, "the screenshot is (nearly) blank"
