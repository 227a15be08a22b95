"""The PID lesson in a live session: the anti-windup dropdown reaches the simulation, and the
symmetric-optimum button moves the sliders (one computation) to the gains of the formula."""
from __future__ import annotations

import pytest

from app.experiments.joint_step.designs import symmetric_optimum_of
from app.ui.chrome import STORAGE_KEY
from app.ui.views.pid import SymmetricOptimumView

from .conftest import wait_until


def test_choice_dropdown_and_tuning_button(connect):
    client, session = connect(storage={STORAGE_KEY: "pid"})
    assert session.lesson.id == "pid" and session.values["antiwindup"] == "none"
    run = client.run()
    client.set_value(client.find("Anti-windup", "Dropdown"), "clamping")
    client.wait_status(run + 1)
    assert session.values["antiwindup"] == "clamp"
    fig = next(f for t, f in client.plots().items() if t.startswith("Anti-windup"))
    mine = [t["name"] for t in fig["data"] if "(the lesson's setting)" in t.get("name", "")]
    assert mine and mine[0].startswith("clamping")

    run = client.run()
    client.click("Set K_p, K_i by the symmetric optimum")
    client.wait_status(run + 1)
    a = next(v for v in session.views if isinstance(v, SymmetricOptimumView))._a
    so = symmetric_optimum_of(a, 2.0)
    # the button sets the formula's gains to the digits their boxes hold: shown and used alike
    def boxed(name, x):
        spec = session.lesson.slider(name)
        return round(x / spec.scale, session.controls.entries[name].decimals) * spec.scale
    kp, ki = boxed("Kp", so.parallel.Kp), boxed("Ki", so.parallel.Ki)
    assert kp == pytest.approx(so.parallel.Kp, rel=1e-3) and kp != so.parallel.Kp
    wait_until(lambda: session.shown_values.get("Kp") == pytest.approx(kp, rel=1e-12)
               and client.run() == session.run, what="the tuned values on the page")
    assert session.values["Kp"] == pytest.approx(kp, rel=1e-12)
    assert session.values["Ki"] == pytest.approx(ki, rel=1e-12)
    assert session.values["Kd"] == 0.0
    assert float(client.find("K_p", "Slider").value) == pytest.approx(kp, rel=1e-12)   # the page moved
    bode = next(f for t, f in client.plots().items() if t.startswith("Bode"))
    texts = [n["text"] for n in bode["layout"]["annotations"]]
    assert any("phase margin 36.9°" in t for t in texts), (texts, session.run, session.shown_values, client.run())
