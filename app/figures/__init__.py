"""Figures: pure functions of the data they draw → plotly specs (dicts) or Markdown. They take
arrays, numbers, transfer functions and the plain dataclasses of `data`; they import nothing of
an experiment, of the page or of viser (an experiment's adapters, e.g.
app.experiments.joint_step.plots, turn its analysis into these data).

    common         colours, axes, the spec and its JSON, thinning, formatting
    notes          every chart's notes placed off its data, or under it as a caption
                   (note_grid: the reference chart they are placed on)
    data           the data drawn: Frame, Run, StepPlot, StructureCompare, LocusPlot, Readout, …
    time_response  step response, the two PD structures, overlays of runs (anti-windup,
                   state-space designs), the ramp's tracking error, the motor's speed step
    voltage        the armature voltage against ±v_max, saturated intervals shaded
    friction       a joint with dry friction: ε against the dead band, v against the break-away
                   voltages, the spells it sticks
    motion         a joint along a motion: J_eff(q(t)), the parts of d_k
    locus          root loci               pole_map  poles and zeros; the designs' poles
    bode           Bode diagrams: the open loop with its margins, the motor, the PID's forms
    sweep          against a parameter: steady errors against K_p, coupling against r
    diagram        the block diagram of the loop (by its Structure)
    motor_diagram  the block diagram of the DC motor
    joint_data     Markdown: the joint's constants an exercise needs
    tables         Markdown: readout, J_eff note, exercises, Routh, PID forms, symmetric optimum,
                   the motor model
"""
from app.figures.bode import pd_lead_spec, bode, bode_spec, motor_bode_spec, pid_forms_spec
from app.figures.common import (BLUE, FONT, GREEN, GREY, MAX_POINTS, ORANGE, RED, figure, fmt, message_spec, placeholder,
                                placeholder_spec, reference_trace, to_json)
from app.figures.data import (DesignPoles, PDLead, ErrorVsGain, Frame, FrictionPlot, JointData, JointMotion, LocusPlot, LoopModels, ModelStability,
                              MotorReadout, PIDForms, Readout, Run, StepPlot, StructureCompare, StructureCurve,
                              SymmetricOptimum, ZieglerNicholsPanel)
from app.figures.diagram import Structure, block_diagram_spec
from app.figures.friction import friction_spec
from app.figures.joint_data import joint_data_markdown
from app.figures.locus import root_locus, root_locus_spec
from app.figures.motion import disturbance_parts_spec, j_eff_motion_spec
from app.figures.motor_diagram import motor_diagram_spec
from app.figures.pole_map import pole_map_spec, pole_zero_spec
from app.figures.sweep import error_vs_gain_spec, gear_sweep_spec
from app.figures.tables import (exercise_focus, exercises, inertia_note, j_eff_note, motor_readout, pct, pid_forms_table, readout,
                                routh_markdown, stability_markdown, stability_panel, symmetric_optimum_text,
                                ziegler_nichols_markdown)
from app.figures.time_response import (antiwindup_spec, motor_speed_step_spec, observer_factors_spec, state_space_spec,
                                       step_response, step_response_spec, structure_compare_spec, tracking_error_spec,
                                       tracking_errors_spec)
from app.figures.voltage import saturated_intervals, voltage_spec

__all__ = [
    "bode", "bode_spec", "motor_bode_spec", "pid_forms_spec",
    "BLUE", "FONT", "GREEN", "GREY", "MAX_POINTS", "ORANGE", "RED", "figure", "fmt", "message_spec", "placeholder",
    "placeholder_spec", "reference_trace", "to_json",
    "DesignPoles", "PDLead", "pd_lead_spec", "ErrorVsGain", "Frame", "JointMotion", "LocusPlot", "LoopModels",
    "ModelStability", "MotorReadout", "PIDForms", "Readout", "Run",
    "StepPlot", "StructureCompare", "StructureCurve", "SymmetricOptimum", "ZieglerNicholsPanel",
    "Structure", "block_diagram_spec", "root_locus", "root_locus_spec", "disturbance_parts_spec",
    "j_eff_motion_spec", "motor_diagram_spec", "pole_map_spec", "pole_zero_spec", "error_vs_gain_spec",
    "gear_sweep_spec", "exercise_focus", "exercises", "inertia_note", "j_eff_note", "motor_readout", "pct", "pid_forms_table",
    "readout", "routh_markdown", "stability_markdown", "stability_panel", "symmetric_optimum_text",
    "ziegler_nichols_markdown", "antiwindup_spec", "observer_factors_spec", "motor_speed_step_spec",
    "state_space_spec", "step_response", "step_response_spec", "structure_compare_spec", "tracking_error_spec",
    "tracking_errors_spec",
    "saturated_intervals", "voltage_spec", "FrictionPlot", "friction_spec", "JointData", "joint_data_markdown",
]
