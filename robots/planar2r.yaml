# armlab robot file; the schema is documented at the top of robots/pendulum.yaml.
name: planar2r
title: "Planar 2R arm in a vertical plane"
urdf: planar2r.urdf
ee_frame: tip
home: home
poses:
  home: [pi/4, -pi/2]     # upper arm 45 deg up, forearm 45 deg down: far from singular
  stretched: [0, 0]       # q2 = 0: boundary singularity, largest gravity load on joint 1
  folded: [pi/2, -5*pi/6] # elbow folded back: close to the inner singularity q2 = pi
provenance: >
  Invented teaching arm (rod-like links, see planar2r.urdf). Motor 1 borrows the PUMA 560
  big-motor values, motor 2 its wrist-motor values (J_m, B_m from Corke & Armstrong-Helouvry,
  ICRA 1994); electrical values and gears are plausible choices.
  Here the link inertia is comparable to or larger than the rotor's: r1^2 d_11 ranges over
  about (1.9 .. 5.0)e-4 kg m^2 against J_m1 = 2.0e-4, and r2^2 d_22 = 1.2e-4 against
  J_m2 = 3.3e-5, so J_eff changes markedly with the pose (unlike the pendulum).
actuators:
  - joint: joint1
    Jm: 200.0e-6
    G: 50
    Bm: 0.817e-3
    R: 1.6
    L: 4.8e-3
    Km: 0.228
    Kb: 0.228
    v_max: 40.0
    illustrative: [G, R, L, v_max]
  - joint: joint2
    Jm: 33.0e-6
    G: 30
    Bm: 71.2e-6
    R: 3.5
    L: 3.5e-3
    Km: 0.07
    Kb: 0.07
    v_max: 40.0
    illustrative: [G, R, L, Km, Kb, v_max]
