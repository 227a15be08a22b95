"""Robot files and the link dynamics, checked against published values and independent models."""
from __future__ import annotations

from dataclasses import replace

import concurrent.futures
import math
import runpy

import numpy as np
import pinocchio as pin
import pytest

from app import ROBOTS_DIR
from app.physics.robot import RobotFileError, load_robot, list_robots

PI = math.pi
RNG_SEED = 20240601


def random_states(robot, n, seed=RNG_SEED):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = robot.q_lower + (robot.q_upper - robot.q_lower) * rng.random(robot.nq)
        yield q, rng.normal(size=robot.nq), rng.normal(size=robot.nq)


# --- PUMA 560: Corke & Armstrong-Hélouvry, ICRA 1994 -------------------------------------------
def test_puma_gravity_at_qn_matches_published_check_value(puma):
    assert np.allclose(puma.poses["qn"], [0, PI / 4, PI, 0, PI / 4, 0], atol=1e-15)
    g = puma.gravity(puma.poses["qn"])
    assert np.abs(g - [0, 31.6399, 6.0351, 0, 0.0283, 0]).max() < 2e-3


def test_puma_gear_ratios_and_reflected_rotor_inertia(puma):
    G = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686]
    Jm = [200e-6] * 3 + [33e-6] * 3
    for act, G_k, Jm_k in zip(puma.actuators, G, Jm):
        assert act.r == pytest.approx(1 / abs(G_k), rel=1e-15)
        assert act.Jm == Jm_k
    armature = [a.armature for a in puma.actuators]
    # the paper rounds to three decimals: agree to half a unit of the last digit
    assert armature == pytest.approx([0.784, 2.325, 0.577, 0.191, 0.171, 0.194], abs=5e-4)


def test_puma_friction_and_limits_as_published(puma):
    assert [a.Bm for a in puma.actuators] == [1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6]
    assert [(a.tau_c_pos, a.tau_c_neg) for a in puma.actuators][0] == (0.395, -0.435)
    assert puma.actuators[1].Km == 0.228
    assert all(a.Kb == a.Km for a in puma.actuators)
    assert np.degrees(puma.q_upper) == pytest.approx([160, 110, 135, 266, 100, 266], rel=1e-12)
    assert np.array_equal(puma.q_lower, -puma.q_upper)
    assert puma.poses["qr"] == pytest.approx([0, PI / 2, -PI / 2, 0, 0, 0], abs=1e-15)
    assert puma.model.armature == pytest.approx(np.zeros(6), abs=0)   # links only


def test_committed_puma_urdf_is_the_generator_output():
    generator = runpy.run_path(str(ROBOTS_DIR / "make_puma560.py"))   # not __main__: no write
    assert (ROBOTS_DIR / "puma560.urdf").read_text(encoding="utf-8") == generator["urdf"]()


def dh(theta, d, a, alpha):
    """Standard DH: Rz(θ) Tz(d) Tx(a) Rx(α)."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0, sa, ca, d],
                     [0, 0, 0, 1]])


PUMA_DH = [(0.67183, 0, PI / 2), (0, 0.4318, 0), (0.15005, 0.0203, -PI / 2),
           (0.4318, 0, PI / 2), (0, 0, -PI / 2), (0, 0, 0)]


def test_puma_kinematics_match_an_independent_dh_chain(puma):
    for q, _, _ in random_states(puma, 5):
        frames = dict(puma.fk(q))
        T = np.eye(4)
        for i, (d, a, alpha) in enumerate(PUMA_DH, start=1):
            # URDF link i = DH frame i-1 turned by θ_i about its z axis
            assert np.abs(frames[f"link{i}"] - T @ dh(q[i - 1], 0, 0, 0)).max() < 1e-9
            T = T @ dh(q[i - 1], d, a, alpha)
        assert np.abs(puma.ee_position(q) - T[:3, 3]).max() < 1e-9


def test_puma_jacobian_is_the_derivative_of_the_tool_position(puma):
    h = 1e-6
    for q, v, _ in random_states(puma, 3):
        x_dot = (puma.ee_position(q + h * v) - puma.ee_position(q - h * v)) / (2 * h)
        J = puma.jacobian(q)
        assert J.shape == (6, 6)
        assert np.abs(J[:3] @ v - x_dot).max() < 1e-7


def test_puma_dynamics_identities(puma):
    m, data = puma.model, puma.model.createData()
    h = 1e-6
    for q, v, a in random_states(puma, 5):
        M, C, g = puma.mass_matrix(q), puma.coriolis(q, v), puma.gravity(q)
        assert np.array_equal(M, M.T)
        tau = pin.rnea(m, data, q, v, a)
        assert np.abs(tau - (M @ a + puma.nle(q, v))).max() < 1e-9
        assert np.abs(puma.nle(q, v) - (C @ v + g)).max() < 1e-9
        M_dot = (puma.mass_matrix(q + h * v) - puma.mass_matrix(q - h * v)) / (2 * h)
        N = M_dot - 2 * C
        assert np.abs(N + N.T).max() < 1e-6
        assert np.abs(pin.aba(m, data, q, v, tau) - a).max() < 1e-8


def test_puma_j_eff_against_crba(puma):
    data = puma.model.createData()
    for q, _, _ in random_states(puma, 3):
        M = pin.crba(puma.model, data, q)
        for k, act in enumerate(puma.actuators):
            assert puma.j_eff(k, q) == pytest.approx(act.Jm + act.r**2 * M[k, k], rel=1e-12)


def test_j_eff_range(puma, pendulum):
    for k in range(puma.nq):
        rng = puma.j_eff_range(k)
        assert rng.min <= rng.mean <= rng.worst
        assert rng.worst == pytest.approx(puma.j_eff(k, rng.q_worst), rel=1e-12)
        assert np.all(puma.q_lower <= rng.q_worst) and np.all(rng.q_worst <= puma.q_upper)
        assert puma.j_eff_range(k) == rng or puma.j_eff_range(k).worst == rng.worst   # cached
    # another motor on the same links: J_m' + r'² d_kk with the same extremes, without resampling
    a = puma.actuators[0]
    other = puma.with_actuators((replace(a, r=0.02, Jm=1e-4),) + puma.actuators[1:])
    d_max = (puma.j_eff_range(0).worst - a.Jm) / a.r**2
    assert other.j_eff_range(0).worst == pytest.approx(1e-4 + 0.02**2 * d_max, rel=1e-12)
    assert other.j_eff_range(0).worst == pytest.approx(other.j_eff(0, puma.j_eff_range(0).q_worst), rel=1e-12)
    assert puma.j_eff_range(0).worst > 1.5 * puma.j_eff_range(0).min   # d_11 varies with the arm
    single = pendulum.j_eff_range(0)
    assert single.min == pytest.approx(single.worst, rel=1e-12)
    assert single.mean == pytest.approx(single.worst, rel=1e-12)


def test_disturbance_completes_the_joint_equation(puma, planar):
    for robot in (puma, planar):
        data = robot.model.createData()
        for q, v, a in random_states(robot, 3):
            tau = pin.rnea(robot.model, data, q, v, a)
            M = robot.mass_matrix(q)
            for k in range(robot.nq):
                assert tau[k] == pytest.approx(M[k, k] * a[k] + robot.disturbance(k, q, v, a),
                                               abs=1e-9)


# --- planar 2R against the textbook closed form --------------------------------------------------
# values of robots/planar2r.urdf (rods: I = m (3 r² + l²) / 12 about the COM, normal to the plane)
M1, M2, L1, LC1, LC2 = 3.0, 2.0, 0.5, 0.25, 0.2
I1 = 3.0 * (3 * 0.025**2 + 0.5**2) / 12
I2 = 2.0 * (3 * 0.02**2 + 0.4**2) / 12
GRAV = 9.81


def planar_hand_model(q, v):
    """Angles from the horizontal, counter-clockwise (axis +x, links along +y, gravity −z)."""
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    m11 = I1 + I2 + M1 * LC1**2 + M2 * (L1**2 + LC2**2 + 2 * L1 * LC2 * c2)
    m12 = I2 + M2 * (LC2**2 + L1 * LC2 * c2)
    m22 = I2 + M2 * LC2**2
    h = -M2 * L1 * LC2 * s2
    C = np.array([[h * v[1], h * (v[0] + v[1])], [-h * v[0], 0.0]])   # Christoffel form
    c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
    g = GRAV * np.array([(M1 * LC1 + M2 * L1) * c1 + M2 * LC2 * c12, M2 * LC2 * c12])
    return np.array([[m11, m12], [m12, m22]]), C, g


def test_planar2r_matches_the_hand_derived_model(planar):
    for q, v, _ in random_states(planar, 10):
        M, C, g = planar_hand_model(q, v)
        assert np.abs(planar.mass_matrix(q) - M).max() < 1e-9
        assert np.abs(planar.coriolis(q, v) - C).max() < 1e-9
        assert np.abs(planar.coriolis(q, v) @ v - C @ v).max() < 1e-9
        assert np.abs(planar.gravity(q) - g).max() < 1e-9


def test_planar2r_tip_and_poses(planar):
    q = planar.q_home()
    tip = [0, L1 * math.cos(q[0]) + 0.4 * math.cos(q[0] + q[1]),
           0.7 + L1 * math.sin(q[0]) + 0.4 * math.sin(q[0] + q[1])]
    assert np.abs(planar.ee_position(q) - tip).max() < 1e-12
    J = planar.jacobian(planar.poses["stretched"])[[1, 2]]           # planar rows (y, z)
    assert abs(np.linalg.det(J)) < 1e-12
    assert abs(np.linalg.det(planar.jacobian(q)[[1, 2]])) > 0.1
    assert [a.r for a in planar.actuators] == pytest.approx([1 / 50, 1 / 30], rel=1e-15)


def test_pendulum_is_the_textbook_plant(pendulum):
    d11 = 0.03395 + 2.0 * 0.225**2
    for q in (0.0, 0.7, -2.0):
        assert pendulum.mass_matrix([q])[0, 0] == pytest.approx(d11, rel=1e-12)
        g = 2.0 * GRAV * 0.225 * math.sin(q)
        assert pendulum.gravity([q])[0] == pytest.approx(g, abs=1e-12)
    act = pendulum.actuators[0]
    assert act.r == 0.01 and act.illustrative
    assert act.r**2 * d11 < 0.1 * act.Jm        # the gear reduction dominates, as documented


# --- every shipped robot ------------------------------------------------------------------------
@pytest.mark.parametrize("name", list_robots())
def test_every_robot_loads_with_a_positive_definite_mass_matrix(name):
    robot = load_robot(name)
    assert robot.nq == len(robot.actuators) == len(robot.joint_names) > 0
    M = robot.mass_matrix(robot.q_home())
    assert np.array_equal(M, M.T)
    assert np.linalg.eigvalsh(M).min() > 1e-6
    assert all(v.shape in ("box", "cylinder", "sphere") for v in robot.visuals)
    assert {name for name, _ in robot.fk(robot.q_home())} == {v.link for v in robot.visuals}
    assert load_robot(robot.source) is robot                  # cached by resolved path


def test_list_robots():
    assert {"pendulum", "planar2r", "puma560"} <= set(list_robots())


def test_shared_robot_is_safe_across_threads(puma):
    states = list(random_states(puma, 64))
    expected = [puma.mass_matrix(q) @ a + puma.nle(q, v) for q, v, a in states]

    def work(i):
        q, v, a = states[i]
        return puma.mass_matrix(q) @ a + puma.nle(q, v)

    jobs = list(range(len(states))) * 4
    with concurrent.futures.ThreadPoolExecutor(8) as pool:
        got = list(pool.map(work, jobs))
    for i, tau in zip(jobs, got):
        assert np.array_equal(tau, expected[i])


def test_with_actuators(puma, planar):
    swapped = puma.with_actuators(reversed(puma.actuators))
    assert swapped.actuators[0] is puma.actuators[-1] and swapped.model is puma.model
    with pytest.raises(ValueError):
        puma.with_actuators(planar.actuators)


# --- refusals -------------------------------------------------------------------------------------
GOOD_INERTIAL = ('<inertial><origin xyz="0 0 -0.2"/><mass value="1.5"/>'
                 '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial>')

URDF = """<?xml version="1.0"?>
<robot name="broken">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper_arm"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="0" velocity="0"/>
  </joint>
  <link name="upper_arm">{inertial}</link>
  <joint name="tip_joint" type="fixed"><parent link="upper_arm"/><child link="tip"/></joint>
  <link name="tip"/>
</robot>
"""

ACTUATOR = dict(joint="shoulder", Jm="200.0e-6", G="100", Bm="1.0e-3", R="1.6", L="4.8e-3",
                Km="0.228", Kb="0.228", v_max="40")


def write_robot(tmp_path, inertial=GOOD_INERTIAL, actuators=(ACTUATOR,), extra="",
                poses=(("down", "[0]"), ("up", "[pi/2]")), ee_frame="tip"):
    (tmp_path / "broken.urdf").write_text(URDF.format(inertial=inertial))
    lines = ["name: broken", "title: Broken", "urdf: broken.urdf", f"ee_frame: {ee_frame}",
             "home: down", "poses:", *(f"  {k}: {v}" for k, v in poses), "actuators:",
             *("  - {" + ", ".join(f"{k}: {v}" for k, v in a.items()) + "}" for a in actuators)]
    (tmp_path / "broken.yaml").write_text("\n".join(lines) + "\n" + extra)
    return tmp_path / "broken.yaml"


def test_the_template_itself_loads(tmp_path):
    robot = load_robot(write_robot(tmp_path, poses=(("down", "[0]"), ("side", "[2]"))))
    assert robot.nq == 1 and robot.actuators[0].r == 0.01


def refused(path, *fragments):
    with pytest.raises(RobotFileError) as info:
        load_robot(path)
    for fragment in fragments:
        assert fragment in str(info.value), str(info.value)
    return str(info.value)


@pytest.mark.parametrize("inertial, problem", [
    ("", "no <inertial>"),
    (GOOD_INERTIAL.replace('value="1.5"', 'value="0"'), "mass must be > 0"),
    (GOOD_INERTIAL.replace('value="1.5"', 'value="-1.0"'), "mass must be > 0 (got -1.0)"),
    (GOOD_INERTIAL.replace('ixx="0.02"', 'ixx="0.05"'), "triangle inequality"),
    (GOOD_INERTIAL.replace('ixy="0"', 'ixy="0.03"'), "positive definite"),
    (GOOD_INERTIAL.replace('izz="0.001"', 'izz="0"'), "positive definite"),
    (GOOD_INERTIAL.replace('iyy="0.02"', 'iyy="abc"'), "inertia iyy: must be a number"),
])
def test_refuses_unphysical_links(tmp_path, inertial, problem):
    message = refused(write_robot(tmp_path, inertial=inertial), "broken.urdf", "upper_arm", problem)
    assert message.startswith(str(tmp_path / "broken.urdf"))


def test_a_fixed_child_may_carry_the_inertial_of_a_moving_body(tmp_path):
    path = write_robot(tmp_path, inertial="")
    urdf = (tmp_path / "broken.urdf").read_text()
    (tmp_path / "broken.urdf").write_text(urdf.replace('<link name="tip"/>',
                                                       f'<link name="tip">{GOOD_INERTIAL}</link>'))
    assert load_robot(path).mass_matrix([0.3])[0, 0] > 0


def test_refuses_mesh_visuals(tmp_path):
    inertial = GOOD_INERTIAL + '<visual><geometry><mesh filename="arm.stl"/></geometry></visual>'
    refused(write_robot(tmp_path, inertial=inertial), "broken.urdf", "upper_arm", "mesh")


@pytest.mark.parametrize("change, fragments", [
    (dict(Km="abc"), ["actuators[0].Km: must be a number > 0, got 'abc'"]),
    (dict(Bm="-1.0e-3"), ["actuators[0].Bm: must be a number >= 0"]),
    (dict(G="0.5"), ["actuators[0].G: |G|"]),
    (dict(G=None, r="2.0"), ["actuators[0]", "gear ratio r"]),
    (dict(G=None), ["actuators[0]", "exactly one of G"]),
    (dict(joint="elbow"), ["actuators[0].joint", "'elbow'"]),
    (dict(Kt="0.2"), ["actuators[0]", "unknown Kt"]),
    (dict(R=None), ["actuators[0]", "missing R"]),
    (dict(Tc="[0.1, 0.2]"), ["actuators[0].Tc[1]: must be a number <= 0"]),
    (dict(illustrative="[Rm]"), ["actuators[0].illustrative"]),
])
def test_refuses_bad_actuator_fields(tmp_path, change, fragments):
    actuator = {k: v for k, v in {**ACTUATOR, **change}.items() if v is not None}
    refused(write_robot(tmp_path, actuators=(actuator,)), "broken.yaml", *fragments)


@pytest.mark.parametrize("kwargs, fragments", [
    (dict(actuators=(ACTUATOR, ACTUATOR)), ["actuators: 2 entries"]),
    (dict(poses=(("down", "[0]"), ("bad", "[2.5]"))), ["poses.bad[0]", "outside the joint limits"]),
    (dict(poses=(("down", "[0, 1]"),)), ["poses.down: must be a list of 1"]),
    (dict(poses=(("down", "[abc]"),)), ["poses.down[0]: must be a number"]),
    (dict(ee_frame="gripper"), ["ee_frame", "gripper"]),
    (dict(extra="colour: red\n"), ["unknown colour"]),
    (dict(extra="home: up\n"), ["not valid YAML"]),               # a duplicate key
])
def test_refuses_bad_yaml_structure(tmp_path, kwargs, fragments):
    refused(write_robot(tmp_path, **kwargs), "broken.yaml", *fragments)


def test_refuses_a_name_that_is_not_the_file_name(tmp_path):
    path = write_robot(tmp_path)
    path.write_text(path.read_text().replace("name: broken", "name: other"))
    refused(path, "broken.yaml", "name:")


def test_a_pose_may_be_declared_beyond_the_limits(tmp_path):
    path = write_robot(tmp_path, poses=(("down", "[0]"), ("bad", "[2.5]")),
                       extra="poses_beyond_limits: [bad]\n")
    assert load_robot(path).poses["bad"][0] == 2.5


def test_unknown_robot_name():
    with pytest.raises(RobotFileError, match="no_such_arm.yaml"):
        load_robot("no_such_arm")
