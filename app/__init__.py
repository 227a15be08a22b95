"""armlab: an interactive lab for feedback control of rigid robot manipulators."""
import os
from pathlib import Path

# Every matrix here is tiny (≤ 24×24): a multi-threaded BLAS only adds wake-up latency, which
# showed as 4–44 ms spikes of a 3×3 matrix exponential under load. Set before numpy loads
# (unless the user chose otherwise).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parent.parent
ROBOTS_DIR = ROOT / "robots"
LESSONS_DIR = ROOT / "lessons"
