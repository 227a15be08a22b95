# armlab robot file: what a URDF cannot say (actuators, named poses, end effector, provenance).
#
# Schema (checked by app/physics/robot.py, every unknown or missing key is refused):
#   name, title        str
#   urdf               str, path of the URDF relative to this file (links, inertials, limits)
#   ee_frame           str, a frame (link) of the URDF
#   home               str, one of the keys of poses
#   poses              {name: [q_1 .. q_n]} in rad; an entry may also be written "pi/2", "-3*pi/4"
#   poses_beyond_limits  (optional) [pose names] allowed outside the URDF joint limits
#   provenance         (optional) str, where the numbers come from
#   actuators          one per movable joint, in URDF chain order (= model velocity order):
#     joint            str, URDF joint name
#     Jm               rotor inertia, motor side (kg m^2), > 0
#     G | r            exactly one: G = theta_m / q as published (|G| >= 1, sign = turning
#                      direction, dropped: r = 1/|G|), or r = q / theta_m in (0, 1]
#     Bm               viscous friction, motor side (N m s/rad), >= 0
#     Tc               (optional) [Tc+ >= 0, Tc- <= 0] Coulomb friction, motor side (N m), for
#                      q_dot > 0 / q_dot < 0; default [0, 0]
#     R, L             armature resistance (ohm) and inductance (H), > 0
#     Km, Kb           torque constant (N m/A) and back-emf constant (V s/rad), > 0 (Kb = Km in SI)
#     v_max            armature voltage limit (V), > 0
#     illustrative     (optional) [field names]: plausible choices of ours, not published data
name: pendulum
title: "Geared pendulum (one link, one DC motor)"
urdf: pendulum.urdf
ee_frame: tip
home: down
poses:
  down: [0]
  horizontal: [pi/2]
  up: [pi]            # the unstable equilibrium
provenance: >
  Invented teaching plant. The motor borrows the published PUMA 560 big-motor values
  (J_m, B_m from Corke & Armstrong-Helouvry, ICRA 1994; K_m = 0.228 N m/A from Corke, Robotics,
  Vision and Control, ch. 9); R, L, v_max and the gear are plausible choices.
  Gear reduction dominates: r^2 d_11 = 1.35e-5 kg m^2 is 7 % of J_m = 2.0e-4 kg m^2, so J_eff
  hardly depends on the load (and d_11 = 0.1352 kg m^2 is constant anyway).
actuators:
  - joint: joint1
    Jm: 200.0e-6
    r: 0.01
    Bm: 0.817e-3
    R: 1.6
    L: 4.8e-3
    Km: 0.228
    Kb: 0.228
    v_max: 40.0
    illustrative: [r, R, L, v_max]
