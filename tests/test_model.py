"""The PR2 MJCF model against ../shared/pr2_kinematics.md."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from placebench.exceptions import MissingElementError, ModelError
from placebench.robot import model as model_mod
from placebench.robot.model import load_scene_spec, pr2_xml
from placebench.robot.names import ARM_JOINT_SUFFIXES, HEAD_CAMERA, HOME_KEYFRAME, ArmNames, Side
from placebench.sim.mjcf import compile_spec, element_id

# (lower, upper) from the facts; None for continuous joints.
RIGHT_ARM_RANGES = {
    "shoulder_pan_joint": (-2.2854, 0.7146),
    "shoulder_lift_joint": (-0.5236, 1.3963),
    "upper_arm_roll_joint": (-3.9, 0.8),
    "elbow_flex_joint": (-2.3213, 0.0),
    "forearm_roll_joint": None,
    "wrist_flex_joint": (-2.18, 0.0),
    "wrist_roll_joint": None,
}
LEFT_MIRRORED = {"shoulder_pan_joint": (-0.7146, 2.2854), "upper_arm_roll_joint": (-0.8, 3.9)}
OTHER_RANGES = {
    "torso_lift_joint": (0.0, 0.33),
    "head_pan_joint": (-3.007, 3.007),
    "head_tilt_joint": (-0.4712, 1.3963),
}


def _site(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> np.ndarray:
    return data.site_xpos[element_id(model, mujoco.mjtObj.mjOBJ_SITE, name)].copy()


def _fk(model: mujoco.MjModel, torso: float) -> mujoco.MjData:
    data = mujoco.MjData(model)
    data.qpos[model.jnt_qposadr[model.joint("torso_lift_joint").id]] = torso
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    return data


def test_robot_and_scene_compile_without_warnings(scene_model: mujoco.MjModel) -> None:
    robot = compile_spec(mujoco.MjSpec.from_file(str(pr2_xml())))
    assert robot.nu == scene_model.nu == 22
    data = mujoco.MjData(scene_model)
    mujoco.mj_resetDataKeyframe(scene_model, data, scene_model.key(HOME_KEYFRAME).id)
    mujoco.mj_step(scene_model, data, nstep=500)
    assert all(w.number == 0 for w in data.warning)


def test_compiler_uses_radians_and_autolimits() -> None:
    text = pr2_xml().read_text()
    assert 'angle="radian"' in text
    assert 'autolimits="true"' in text


def test_joint_ranges_equal_the_facts(scene_model: mujoco.MjModel) -> None:
    m = scene_model
    expected: dict[str, tuple[float, float] | None] = dict(OTHER_RANGES)
    for side in Side:
        for suffix in ARM_JOINT_SUFFIXES:
            rng = RIGHT_ARM_RANGES[suffix]
            if side is Side.LEFT and suffix in LEFT_MIRRORED:
                rng = LEFT_MIRRORED[suffix]
            expected[side.prefix + suffix] = rng
    for name, rng in expected.items():
        j = m.joint(name)
        if rng is None:
            assert not m.jnt_limited[j.id], name
        else:
            assert m.jnt_limited[j.id], name
            np.testing.assert_allclose(m.jnt_range[j.id], rng, atol=1e-9, err_msg=name)
    for side in Side:
        for fj in ArmNames.of(side).finger_joints:
            np.testing.assert_allclose(m.jnt_range[m.joint(fj).id], (0.0, 0.045))


@pytest.mark.parametrize(("torso", "z"), [(0.0, 0.7907), (0.33, 1.1207)])
def test_tool_frames_at_zero_pose(scene_model: mujoco.MjModel, torso: float, z: float) -> None:
    data = _fk(scene_model, torso)
    for side, y in ((Side.RIGHT, -0.188), (Side.LEFT, 0.188)):
        np.testing.assert_allclose(
            _site(scene_model, data, ArmNames.of(side).tool_frame), (0.951, y, z), atol=1e-3
        )
        p = side.prefix
        elbow = data.xpos[scene_model.body(f"{p}elbow_flex_link").id]
        wrist = data.xpos[scene_model.body(f"{p}wrist_flex_link").id]
        shoulder = data.xpos[scene_model.body(f"{p}shoulder_pan_link").id]
        np.testing.assert_allclose(shoulder, (-0.05, y, z), atol=1e-3)
        assert elbow[0] == pytest.approx(0.45, abs=1e-3)
        assert wrist[0] == pytest.approx(0.771, abs=1e-3)


@pytest.mark.parametrize(("torso", "z"), [(0.0, 1.464), (0.33, 1.794)])
def test_head_camera_at_the_facts(scene_model: mujoco.MjModel, torso: float, z: float) -> None:
    data = _fk(scene_model, torso)
    cam = scene_model.camera(HEAD_CAMERA).id
    np.testing.assert_allclose(data.cam_xpos[cam], (-0.146, -0.0175, z), atol=1e-3)
    np.testing.assert_allclose(_site(scene_model, data, HEAD_CAMERA), (-0.146, -0.0175, z), atol=1e-3)
    # MuJoCo camera looks along -z; at the zero pose that is the world +x axis.
    axis = -data.cam_xmat[cam].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(axis, (1.0, 0.0, 0.0), atol=1e-9)
    # ROS optical frame: z forward, x right, y down.
    site_rot = data.site_xmat[scene_model.site(HEAD_CAMERA).id].reshape(3, 3)
    np.testing.assert_allclose(site_rot[:, 2], (1, 0, 0), atol=1e-9)
    np.testing.assert_allclose(site_rot[:, 0], (0, -1, 0), atol=1e-9)
    np.testing.assert_allclose(site_rot[:, 1], (0, 0, -1), atol=1e-9)


def test_camera_field_of_view_is_the_kinect(scene_model: mujoco.MjModel) -> None:
    cam = scene_model.camera(HEAD_CAMERA).id
    fovy = float(scene_model.cam_fovy[cam])
    width, height = scene_model.cam_resolution[cam]
    assert (width, height) == (640, 480)
    horizontal = 2 * math.degrees(math.atan(math.tan(math.radians(fovy / 2)) * width / height))
    assert horizontal == pytest.approx(57.0, abs=0.2)
    assert fovy == pytest.approx(44.3, abs=0.1)  # 43 deg nominal; square pixels at 4:3


def test_masses_are_close_to_the_facts(scene_model: mujoco.MjModel) -> None:
    m = scene_model
    facts = {
        "base_link": 116.0,
        "torso_lift_link": 36.25,
        "head_pan_link": 6.339,
        "head_tilt_link": 4.479,
        "r_shoulder_pan_link": 25.80,
        "r_shoulder_lift_link": 2.750,
        "r_upper_arm_roll_link": 6.118,
        "r_elbow_flex_link": 1.903,
        "r_forearm_roll_link": 2.680,
        "r_wrist_flex_link": 0.614,
    }
    for body, mass in facts.items():
        assert m.body_mass[m.body(body).id] == pytest.approx(mass, rel=0.01), body
    palm = m.body_mass[m.body("r_wrist_roll_link").id] + m.body_mass[m.body("r_gripper_palm_link").id]
    assert palm == pytest.approx(0.68, rel=0.01)
    assert float(m.body_subtreemass[m.body("base_footprint").id]) == pytest.approx(245.0, rel=0.02)
    assert np.all(m.body_inertia[1:] > 0)


def test_geom_classes_split_visual_and_collision(scene_model: mujoco.MjModel) -> None:
    m = scene_model
    robot_root = m.body("base_footprint").id
    for g in range(m.ngeom):
        body = int(m.geom_bodyid[g])
        if body == 0 or int(m.body_rootid[body]) != robot_root:
            continue
        name = m.geom(g).name
        if name.endswith("_visual"):
            assert m.geom_contype[g] == 0, name
            assert m.geom_conaffinity[g] == 0, name
            assert m.geom_group[g] == 2, name
        else:
            assert m.geom_group[g] == 3, name
            assert m.geom_contype[g] == 1, name
            assert m.geom_conaffinity[g] == 1, name
    assert m.nexclude >= 20


def test_home_keyframe_has_qpos_ctrl_and_no_self_collision(scene_model: mujoco.MjModel) -> None:
    m = scene_model
    key = m.key(HOME_KEYFRAME)
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, key.id)
    mujoco.mj_forward(m, data)
    assert data.ncon == 0, [(m.geom(c.geom1).name, m.geom(c.geom2).name) for c in data.contact]
    assert data.qpos[m.jnt_qposadr[m.joint("torso_lift_joint").id]] == pytest.approx(0.33)
    for j in range(m.njnt):
        if m.jnt_limited[j]:
            q = data.qpos[m.jnt_qposadr[j]]
            assert m.jnt_range[j, 0] - 1e-9 <= q <= m.jnt_range[j, 1] + 1e-9, m.joint(j).name
    assert np.any(key.ctrl != 0)


def test_home_control_holds_every_joint_for_10_s(scene_model: mujoco.MjModel) -> None:
    m = scene_model
    data = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, data, m.key(HOME_KEYFRAME).id)
    q0 = data.qpos.copy()
    mujoco.mj_step(m, data, nstep=int(10.0 / m.opt.timestep))
    for j in range(m.njnt):
        adr = m.jnt_qposadr[j]
        err = abs(data.qpos[adr] - q0[adr])
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE:
            assert err < 0.01, m.joint(j).name
        else:
            assert err < math.radians(1.0), m.joint(j).name
    data.qpos[:] = data.qpos
    mujoco.mj_forward(m, data)
    assert data.ncon == 0


def test_missing_element_lists_valid_names(scene_model: mujoco.MjModel) -> None:
    with pytest.raises(MissingElementError, match=r"no site named 'r_tool'.*r_gripper_tool_frame"):
        element_id(scene_model, mujoco.mjtObj.mjOBJ_SITE, "r_tool")


def test_model_dir_override_is_checked(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    monkeypatch.setenv(model_mod.MODEL_DIR_ENV, str(tmp_path))
    with pytest.raises(ModelError, match="PR2 model not found"):
        model_mod.pr2_xml()


def test_broken_spec_is_a_model_error() -> None:
    spec = load_scene_spec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="no_such_mesh")
    with pytest.raises(ModelError, match="could not compile"):
        compile_spec(spec)
