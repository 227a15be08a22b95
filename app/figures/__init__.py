"""Figures: pure functions of the data they draw → plotly specs (dicts) or Markdown.

    common         colours, axes, the spec and its JSON, thinning, formatting
    time_response  the step response (simulation over prediction, voltage)
    locus          root loci           bode    Bode diagrams with margins
    tables         readout, J_eff note, exercises (Markdown)
    pd, pid, joint, diagram   the plots of the PD and accuracy, PID and state-space, actuated-joint
                   lessons and the block diagram
"""
from app.figures.bode import bode, bode_spec
from app.figures.common import (BLUE, FONT, GREEN, GREY, MAX_POINTS, ORANGE, RED, figure, fmt, placeholder,
                                placeholder_spec, reference_trace, to_json)
from app.figures.locus import root_locus, root_locus_spec
from app.figures.tables import exercises, j_eff_note, pct, readout
from app.figures.time_response import step_response, step_response_spec

__all__ = ["bode", "bode_spec", "BLUE", "FONT", "GREEN", "GREY", "MAX_POINTS", "ORANGE", "RED", "figure", "fmt",
           "placeholder", "placeholder_spec", "reference_trace", "to_json", "root_locus", "root_locus_spec",
           "exercises", "j_eff_note", "pct", "readout", "step_response", "step_response_spec"]
