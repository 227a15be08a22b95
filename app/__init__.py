"""armlab: an interactive lab for feedback control of rigid robot manipulators."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ROBOTS_DIR = ROOT / "robots"
LESSONS_DIR = ROOT / "lessons"
