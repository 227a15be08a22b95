"""Linear analysis of one joint's loop (course I.2.2–I.2.3): the public API in one place.

The model and its algebra (transfer functions, poles, Routh, crossings, tuning, accuracy)
live in joint_loop.py, the responses drawn from it (step, Bode, root locus, the CLI's
prediction) in response.py, the Routh table of a bare polynomial in routh.py.
Coordinates: motor side, θ = θ_m [rad], u = armature voltage v [V], link-side disturbance
d [N·m] entering as r·d; gains K_p [V/rad], K_d [V·s/rad], K_i [V/(rad·s)].
"""
from app.analysis.joint_loop import (
    GAINS,
    MODELS,
    REDUCTION_LIMIT,
    STRUCTURES,
    CriticalDamping,
    JointLoop,
    ReductionCheck,
    axis_crossings,
    characteristic_affine,
    characteristic_polynomial,
    closed_loop_disturbance,
    closed_loop_poles,
    closed_loop_reference,
    critical_gain,
    damping,
    eps_pos,
    eps_vel,
    is_stable,
    kd_for_critical_damping,
    kp_for_critical_damping,
    open_loop,
    plant,
    plant_disturbance,
    reduction_check,
    routh,
    stable_intervals,
    zero_of_pd,
    zeta_wn,
    dominant_pole,
)
from app.analysis.response import (
    BodeData,
    RootLocus,
    StepMetrics,
    bode_data,
    prediction,
    root_locus,
    root_locus_kd,
    root_locus_kp,
    step_metrics,
)
from app.analysis.routh import RouthResult, routh_array

__all__ = [
    "GAINS", "MODELS", "REDUCTION_LIMIT", "STRUCTURES",
    "BodeData", "CriticalDamping", "JointLoop", "ReductionCheck", "RootLocus", "RouthResult",
    "StepMetrics",
    "axis_crossings", "bode_data", "characteristic_affine", "characteristic_polynomial",
    "closed_loop_disturbance", "closed_loop_poles", "closed_loop_reference", "critical_gain", "damping",
    "eps_pos", "eps_vel", "is_stable", "kd_for_critical_damping", "kp_for_critical_damping", "open_loop",
    "plant", "plant_disturbance", "prediction", "reduction_check", "root_locus", "root_locus_kd",
    "root_locus_kp", "routh", "routh_array", "stable_intervals", "step_metrics", "zero_of_pd", "zeta_wn", "dominant_pole",
]
