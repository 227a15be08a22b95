"""The README's serve command, exactly as written, as a newcomer runs it: a fresh clone, the
system's own `python3` first on the PATH (one that refuses pip under PEP 668, where the machine
has one), nothing installed. It must make the project's virtual environment, install into it,
serve the default lesson on http://127.0.0.1:8080 and print nothing but the URL and the
lessons (after the installer's own lines).

Skipped, with the reason, where the machine has no externally managed system Python, where
port 8080 is taken, or where the checkout is not a git repository to clone.
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

from app import ROOT
from app.headless.wsclient import LabClient

README_SERVE = "bash scripts/serve"          # the README's first command (checked below)
SYSTEM_DIRS = ("/usr/bin", "/bin", "/usr/local/bin")
INSTALL_TIMEOUT_S = 900                      # a fresh environment downloads every package


def _externally_managed_python() -> str | None:
    """A system python3 whose installation is marked EXTERNALLY-MANAGED (PEP 668)."""
    for d in SYSTEM_DIRS:
        exe = Path(d) / "python3"
        if not exe.exists():
            continue
        out = subprocess.run([str(exe), "-c", "import sysconfig; print(sysconfig.get_path('stdlib'))"],
                             capture_output=True, text=True)
        if out.returncode == 0 and (Path(out.stdout.strip()) / "EXTERNALLY-MANAGED").exists():
            return str(exe)
    return None


def _port_taken(port: int) -> bool:
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


def _system_env(python_dir: str) -> dict[str, str]:
    """The environment of a new login: the system's directories first, no virtual environment."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "CONDA_PREFIX") and not k.startswith("ARMLAB_")
           and not k.startswith("PYENV")}
    env["PATH"] = ":".join(dict.fromkeys([python_dir, *SYSTEM_DIRS, "/usr/sbin", "/sbin"]))
    return env


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout: nothing to clone")
    dest = tmp_path_factory.mktemp("newcomer") / "armlab"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(dest)], check=True)
    return dest


def test_readme_names_the_serve_command():
    text = (ROOT / "README.md").read_text()
    assert f"\n    {README_SERVE}\n" in text, "the README's serve command changed: update this test"


def test_serve_command_as_written_with_the_system_python(clone):
    python = _externally_managed_python()
    if python is None:
        pytest.skip("no externally managed (PEP 668) system python3 on this machine")
    if _port_taken(8080):
        pytest.skip("port 8080 is taken: the README's command serves there")
    refuses = subprocess.run([python, "-m", "pip", "install", "--dry-run", "-q", "six"],
                             capture_output=True, text=True)
    assert refuses.returncode != 0 and "externally-managed-environment" in refuses.stderr, \
        "this system python3 accepts pip installs: the test would not show what it means to"
    env = _system_env(str(Path(python).parent))
    proc = subprocess.Popen(["bash", "-c", README_SERVE], cwd=clone, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    lines: list[str] = []
    try:
        deadline = time.monotonic() + INSTALL_TIMEOUT_S
        while time.monotonic() < deadline:
            line = proc.stdout.readline()
            if not line:
                break
            lines.append(line.rstrip("\n"))
            if line.startswith("armlab: serving"):
                break
        out = "\n".join(lines)
        assert any(x.startswith("armlab: serving") for x in lines), f"no server; it printed:\n{out}"
        assert "http://127.0.0.1:8080" in lines[-1]
        assert (clone / ".venv" / "bin" / "armlab").exists()
        venv_python = subprocess.run([str(clone / ".venv/bin/python"), "-c", "import sys; print(sys.base_prefix)"],
                                     capture_output=True, text=True, check=True).stdout.strip()
        assert venv_python == subprocess.run([python, "-c", "import sys; print(sys.base_prefix)"],
                                             capture_output=True, text=True).stdout.strip()
        # the lesson list follows; nothing else (no warning, no banner)
        n = int(re.search(r"serving (\d+) lesson", lines[-1]).group(1))
        listed = [proc.stdout.readline().rstrip("\n") for _ in range(n)]
        assert all(re.match(r"^  (I|II|III)[\d.]*\s+[a-z0-9-]+\s+\S", x) for x in listed), listed
        before = [x for x in lines[:-1] if not x.startswith(("making the virtual environment", "installing armlab"))
                  and not re.match(r"^WARNING: Location '.*' is ignored", x)]   # this machine's pip index config
        assert before == [], f"printed before the URL:\n{out}"
        body = urllib.request.urlopen("http://127.0.0.1:8080/", timeout=10).read().decode()
        assert "<html" in body.lower()
        with LabClient("http://127.0.0.1:8080", timeout=20) as c:
            c.wait_status(1, timeout=60)          # the default lesson computed and sent
            assert c.markdowns(), "no page content"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(40)                      # SIGTERM drains: up to --grace (25 s) for a student still on
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
    rest = proc.stdout.read()
    assert "Warning" not in rest and "Traceback" not in rest, rest
    assert proc.returncode == 0


def test_install_again_reuses_the_environment(clone):
    if not (clone / ".venv" / "bin" / "armlab").exists():
        pytest.skip("the serve test made no environment here")
    python = _externally_managed_python()
    env = _system_env(str(Path(python).parent))
    t0 = time.monotonic()
    out = subprocess.run(["bash", "scripts/install"], cwd=clone, env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout == "" and time.monotonic() - t0 < 30, (out.stdout, out.stderr)


def test_without_the_venv_module_the_serve_command_says_what_to_install(tmp_path):
    """A Debian python3 without python3-venv: nothing is made, the message names the package."""
    real = sys.executable
    fake = tmp_path / "python3"
    fake.write_text(f"""#!/bin/sh
case "$*" in *ensurepip*) echo "No module named 'ensurepip'" >&2; exit 1;; esac
exec {real} "$@"
""")
    fake.chmod(0o755)
    work = tmp_path / "checkout"
    work.mkdir()
    shutil.copytree(ROOT / "scripts", work / "scripts")
    shutil.copy(ROOT / "pyproject.toml", work / "pyproject.toml")
    env = {**_system_env(str(tmp_path)), "ARMLAB_PYTHON": str(fake)}
    out = subprocess.run(["bash", "scripts/serve"], cwd=work, env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 3, (out.stdout, out.stderr)
    ver = f"{sys.version_info[0]}.{sys.version_info[1]}"
    assert f"apt-get install python{ver}-venv" in out.stderr
    assert not (work / ".venv").exists()


def test_dockerfile_mirrors_the_readme_install():
    text = (ROOT / "Dockerfile").read_text()
    assert "RUN bash scripts/install\n" in text and "COPY scripts ./scripts" in text
    assert 'CMD [".venv/bin/armlab", "serve"' in text
