"""The shipped deployment files say what `armlab serve` does: replicas probed on /healthz, the
SIGTERM grace within the platform's, the join code from the environment, websockets passed with
HTTP/1.1 and long timeouts. (The nginx configuration itself runs in
tests/integration/test_replicas.py.)"""
from __future__ import annotations

import re

import yaml

from app import ROOT

DEPLOY = ROOT / "deploy"


def _grace(args) -> float:
    return float(args[args.index("--grace") + 1])


def test_compose_replicas_behind_nginx():
    doc = yaml.safe_load((DEPLOY / "compose.yaml").read_text())
    armlab, proxy = doc["services"]["armlab"], doc["services"]["proxy"]
    assert "--host" in armlab["command"] and "0.0.0.0" in armlab["command"]
    assert "ARMLAB_JOIN_CODE" in armlab["environment"]
    assert "/healthz" in " ".join(armlab["healthcheck"]["test"])
    assert armlab["deploy"]["replicas"] >= 2
    assert int(armlab["stop_grace_period"].rstrip("s")) > _grace(armlab["command"])
    conf = proxy["volumes"][0].split(":")[0]
    assert (DEPLOY / conf).resolve() == (DEPLOY / "nginx" / "armlab.conf").resolve()
    assert proxy["depends_on"]["armlab"]["condition"] == "service_healthy"


def test_kubernetes_deployment_service_ingress():
    docs = {d["kind"]: d for d in yaml.safe_load_all((DEPLOY / "k8s" / "armlab.yaml").read_text())}
    assert set(docs) == {"Deployment", "Service", "Ingress"}
    pod = docs["Deployment"]["spec"]["template"]["spec"]
    (c,) = pod["containers"]
    for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
        assert c[probe]["httpGet"]["path"] == "/healthz"
    assert pod["terminationGracePeriodSeconds"] > _grace(c["args"])
    assert c["env"][0]["name"] == "ARMLAB_JOIN_CODE" and "secretKeyRef" in c["env"][0]["valueFrom"]
    assert docs["Service"]["spec"]["selector"] == docs["Deployment"]["spec"]["selector"]["matchLabels"]
    notes = docs["Ingress"]["metadata"]["annotations"]
    assert int(notes["nginx.ingress.kubernetes.io/proxy-read-timeout"]) >= 3600


def test_nginx_passes_websockets_over_http11():
    conf = (DEPLOY / "nginx" / "armlab.conf").read_text()
    locations = re.findall(r"location[^{]*\{(.*?)\n    \}", conf, flags=re.S)
    assert len(locations) == 2 and all("proxy_http_version 1.1;" in loc for loc in locations)
    assert "proxy_set_header Upgrade $http_upgrade;" in conf and "proxy_read_timeout 3600s;" in conf
