"""Two `armlab serve` replicas behind Debian's nginx with the shipped proxy configuration
(deploy/nginx/armlab.conf, its upstream pointed at the two): two students connecting through the
proxy land on different replicas (each replica's /healthz counts its students) and stay
independent (one moves a slider, the other's page does not change); the proxy's /healthz answers.
`bash scripts/test` installs nginx when it is missing."""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app import ROOT
from app.headless.wsclient import LabClient

from .conftest import free_port, wait_until
from .test_health import status

NGINX = shutil.which("nginx") or ("/usr/sbin/nginx" if Path("/usr/sbin/nginx").exists() else None)


def proxy_config(conf: str, listen: int, upstreams: list[int], tmp: Path) -> str:
    """The shipped server block with the upstream's servers and the port replaced, in a
    top-level configuration that runs in the foreground out of `tmp`."""
    conf = re.sub(r"upstream armlab \{.*?\n\}", "upstream armlab {\n" + "".join(
        f"    server 127.0.0.1:{p};\n" for p in upstreams) + "}", conf, flags=re.S)
    conf = conf.replace("listen 8080;", f"listen 127.0.0.1:{listen};")
    temps = "".join(f"    {k}_temp_path {tmp / k};\n" for k in ("client_body", "proxy", "fastcgi", "uwsgi", "scgi"))
    return (f"daemon off;\nworker_processes 1;\npid {tmp / 'nginx.pid'};\nerror_log {tmp / 'error.log'};\n"
            f"events {{}}\nhttp {{\n    access_log off;\n{temps}{conf}\n}}\n")


def serve(port: int) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--lesson", "geared-joint", "--port", str(port)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def students(port: int) -> int:
    return int(re.match(rb"ok: (\d+) students", status(port)[1]).group(1))


@pytest.mark.skipif(NGINX is None, reason="no nginx: `bash scripts/test` installs Debian's nginx")
def test_two_students_through_nginx_land_on_two_replicas_and_stay_independent(tmp_path):
    ports = [free_port(), free_port()]
    replicas = [serve(p) for p in ports]
    proxy = None
    clients = []
    try:
        for proc in replicas:
            deadline = time.monotonic() + 180
            while time.monotonic() < deadline and "serving" not in proc.stdout.readline():
                pass
        front = free_port()
        conf = tmp_path / "nginx.conf"
        conf.write_text(proxy_config((ROOT / "deploy" / "nginx" / "armlab.conf").read_text(), front, ports, tmp_path))
        proxy = subprocess.Popen([NGINX, "-p", str(tmp_path), "-c", str(conf)], stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True)
        wait_until(lambda: _up(front), what="nginx answering /healthz")
        url = f"http://127.0.0.1:{front}"
        for _ in range(2):
            client = LabClient(url)
            clients.append(client)
            client.wait_status(1, timeout=60)
        assert [students(p) for p in ports] == [1, 1], "the two students should be on different replicas"
        a, b = clients
        before = b.plots()
        run = a.run()
        a.set_slider("K_p", 31.0)
        a.wait_status(run + 1, timeout=60)
        time.sleep(0.5)
        assert b.run() == 1 and b.plots() == before
        assert a.plots() != before
    finally:
        for c in clients:
            c.close()
        if proxy is not None:
            proxy.terminate()
            proxy.wait(timeout=20)
        for proc in replicas:
            proc.terminate()
            proc.wait(timeout=40)


def _up(port: int) -> bool:
    try:
        return status(port)[0] == 200
    except OSError:
        return False
