<!--
  PR2 (Willow Garage) for MuJoCo, built for placebench from the published kinematic facts of
  pr2_description (pr2_common, BSD licence) with primitive geometry only. See README.md (model card).
  Units: m, rad, kg, N, N·m. Joint and frame names follow the PR2's own.
-->
<mujoco model="pr2">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="pr2">
      <joint damping="1.0" armature="0.05"/>
      <site group="4" size="0.005" rgba="1 0.2 0.2 1"/>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" material="pr2_gray"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" contype="1" conaffinity="1" friction="0.8 0.005 0.0001" rgba="0.6 0.3 0.3 0.4"/>
        <default class="finger_pad">
          <geom condim="6" friction="1.5 0.02 0.0005" solref="0.004 1" solimp="0.95 0.99 0.001 0.5 2" priority="1"/>
        </default>
      </default>
      <default class="base_planar">
        <joint damping="0" armature="0"/>
      </default>
      <default class="arm_big">
        <joint damping="2.0" armature="0.3"/>
        <position kp="1500" kv="40" forcerange="-30 30" inheritrange="1"/>
      </default>
      <default class="arm_small">
        <joint damping="0.5" armature="0.05"/>
        <position kp="150" kv="4" forcerange="-10 10" inheritrange="1"/>
      </default>
      <default class="arm_roll">
        <joint damping="1.0" armature="0.1" limited="false"/>
        <position kp="300" kv="6" forcerange="-30 30" ctrlrange="-6.2832 6.2832"/>
      </default>
      <default class="wrist_roll">
        <joint damping="0.3" armature="0.05" limited="false"/>
        <position kp="100" kv="4" forcerange="-10 10" ctrlrange="-6.2832 6.2832"/>
      </default>
      <default class="finger">
        <joint type="slide" axis="0 1 0" range="0 0.045" damping="20" armature="0.05"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="pr2_gray" rgba="0.75 0.75 0.77 1"/>
    <material name="pr2_dark" rgba="0.15 0.15 0.17 1"/>
    <material name="pr2_red" rgba="0.55 0.08 0.08 1"/>
    <material name="pr2_white" rgba="0.92 0.92 0.92 1"/>
    <material name="pr2_pad" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <!-- base_footprint: the planar base, driven over the floor by x, y and yaw joints on the world. -->
    <body name="base_footprint" childclass="pr2">
      <joint name="base_x_joint" class="base_planar" type="slide" axis="1 0 0" limited="false"/>
      <joint name="base_y_joint" class="base_planar" type="slide" axis="0 1 0" limited="false"/>
      <joint name="base_yaw_joint" class="base_planar" type="hinge" axis="0 0 1" limited="false"/>
      <inertial pos="0 0 0" mass="0.01" diaginertia="1e-4 1e-4 1e-4"/>
      <site name="base_footprint" pos="0 0 0"/>
      <body name="base_link" pos="0 0 0.051">
        <inertial pos="-0.061 0 0.1465" mass="116.0" diaginertia="5.0 5.0 8.2"/>
        <geom name="base_lower_visual" class="visual" size="0.325 0.325 0.105" pos="0 0 0.125" material="pr2_dark"/>
        <geom name="base_slab_visual" class="visual" size="0.334 0.334 0.0325" pos="0 0 0.2625" material="pr2_gray"/>
        <geom name="base_column_visual" class="visual" size="0.0395 0.222 0.1805" pos="-0.2945 0 0.4755" material="pr2_gray"/>
        <geom name="fl_caster_visual" class="visual" type="sphere" size="0.028" pos="0.2246 0.2246 -0.0228" material="pr2_dark"/>
        <geom name="fr_caster_visual" class="visual" type="sphere" size="0.028" pos="0.2246 -0.2246 -0.0228" material="pr2_dark"/>
        <geom name="bl_caster_visual" class="visual" type="sphere" size="0.028" pos="-0.2246 0.2246 -0.0228" material="pr2_dark"/>
        <geom name="br_caster_visual" class="visual" type="sphere" size="0.028" pos="-0.2246 -0.2246 -0.0228" material="pr2_dark"/>
        <geom name="base_lower" class="collision" size="0.325 0.325 0.105" pos="0 0 0.125"/>
        <geom name="base_slab" class="collision" size="0.334 0.334 0.0325" pos="0 0 0.2625"/>
        <geom name="base_column" class="collision" size="0.0395 0.222 0.1805" pos="-0.2945 0 0.4755"/>

        <body name="torso_lift_link" pos="-0.05 0 0.739675" gravcomp="1">
          <inertial pos="-0.1 0 -0.0885" mass="36.25" diaginertia="2.77 2.51 0.53"/>
          <joint name="torso_lift_joint" type="slide" axis="0 0 1" range="0 0.33" damping="2000" armature="0"/>
          <geom name="torso_visual" class="visual" size="0.114 0.2 0.41" pos="-0.174 0 -0.096" material="pr2_white"/>
          <geom name="torso" class="collision" size="0.114 0.2 0.41" pos="-0.174 0 -0.096"/>

          <!-- Head: pan, tilt, and the Kinect-1 on its mount. -->
          <body name="head_pan_link" pos="-0.01707 0 0.38145" gravcomp="1">
            <inertial pos="0 0 -0.03" mass="6.339" diaginertia="0.032 0.032 0.032"/>
            <joint name="head_pan_joint" range="-3.007 3.007" damping="5" armature="0.05"/>
            <geom name="head_pan_visual" class="visual" size="0.08 0.1 0.03" pos="0 0 -0.03" material="pr2_dark"/>
            <geom name="head_pan" class="collision" size="0.08 0.1 0.03" pos="0 0 -0.03"/>
            <body name="head_tilt_link" pos="0.068 0 0" gravcomp="1">
              <inertial pos="-0.05 0 0.1" mass="4.479" diaginertia="0.028 0.022 0.03"/>
              <joint name="head_tilt_joint" axis="0 1 0" range="-0.4712 1.3963" damping="6" armature="0.05"/>
              <geom name="head_visual" class="visual" size="0.09 0.12 0.05" pos="0 0 0.05" material="pr2_gray"/>
              <geom name="head_mount_post_visual" class="visual" size="0.02 0.02 0.06" pos="-0.147 0 0.18" material="pr2_dark"/>
              <geom name="kinect_visual" class="visual" size="0.035 0.14 0.025" pos="-0.184 -0.0025 0.292" material="pr2_dark"/>
              <geom name="kinect_lens_visual" class="visual" type="cylinder" size="0.008 0.002" pos="-0.149 -0.0175 0.292" zaxis="1 0 0" material="pr2_white"/>
              <geom name="head" class="collision" size="0.09 0.12 0.05" pos="0 0 0.05"/>
              <geom name="kinect" class="collision" size="0.035 0.14 0.025" pos="-0.184 -0.0025 0.292"/>
              <site name="head_plate_frame" pos="0.0232 0 0.0645"/>
              <site name="head_mount_link" pos="-0.1148 0 0.1555"/>
              <site name="head_mount_kinect_ir_link" pos="-0.147067 0.0125 0.291953"/>
              <site name="head_mount_kinect_rgb_link" pos="-0.147067 -0.0175 0.291953"/>
              <!-- Optical frame (ROS convention): z forward, x right, y down. -->
              <site name="head_mount_kinect_rgb_optical_frame" pos="-0.147067 -0.0175 0.291953" xyaxes="0 -1 0 0 0 -1"/>
              <!-- MuJoCo camera convention: looks along -z with y up. 57 deg horizontal at 640x480. -->
              <camera name="head_mount_kinect_rgb_optical_frame" pos="-0.147067 -0.0175 0.291953" xyaxes="0 -1 0 0 0 1" fovy="44.3" resolution="640 480"/>
            </body>
          </body>

          <!-- Right arm. -->
          <body name="r_shoulder_pan_link" pos="0 -0.188 0" gravcomp="1">
            <inertial pos="0 0 -0.1" mass="25.7993" diaginertia="0.866 0.874 0.274"/>
            <joint name="r_shoulder_pan_joint" class="arm_big" axis="0 0 1" range="-2.2854 0.7146"/>
            <geom name="r_shoulder_pan_visual" class="visual" type="cylinder" size="0.1 0.2" pos="0 0 -0.1" material="pr2_white"/>
            <geom name="r_shoulder_pan" class="collision" type="cylinder" size="0.1 0.2" pos="0 0 -0.1"/>
            <body name="r_shoulder_lift_link" pos="0.1 0 0" gravcomp="1">
              <inertial pos="0.02 0 0" mass="2.74988" diaginertia="0.0216 0.021 0.02"/>
              <joint name="r_shoulder_lift_joint" class="arm_big" axis="0 1 0" range="-0.5236 1.3963"/>
              <geom name="r_shoulder_lift_visual" class="visual" type="cylinder" size="0.08 0.06" zaxis="0 1 0" material="pr2_dark"/>
              <geom name="r_shoulder_lift" class="collision" type="cylinder" size="0.08 0.06" zaxis="0 1 0"/>
              <body name="r_upper_arm_roll_link" gravcomp="1">
                <inertial pos="0.21 0 0" mass="6.11769" diaginertia="0.0154 0.0747 0.0761"/>
                <joint name="r_upper_arm_roll_joint" class="arm_big" axis="1 0 0" range="-3.9 0.8"/>
                <geom name="r_upper_arm_visual" class="visual" type="capsule" size="0.075" fromto="0.12 0 0 0.38 0 0" material="pr2_white"/>
                <geom name="r_upper_arm" class="collision" type="capsule" size="0.075" fromto="0.12 0 0 0.38 0 0"/>
                <site name="r_upper_arm_link" pos="0 0 0"/>
                <body name="r_elbow_flex_link" pos="0.4 0 0" gravcomp="1">
                  <inertial pos="0.01 0 -0.012" mass="1.90327" diaginertia="0.0035 0.0042 0.0044"/>
                  <joint name="r_elbow_flex_joint" class="arm_big" axis="0 1 0" range="-2.3213 0"/>
                  <geom name="r_elbow_flex_visual" class="visual" type="cylinder" size="0.06 0.055" zaxis="0 1 0" material="pr2_dark"/>
                  <geom name="r_elbow_flex" class="collision" type="cylinder" size="0.06 0.055" zaxis="0 1 0"/>
                  <body name="r_forearm_roll_link" gravcomp="1">
                    <inertial pos="0.18 0 -0.009" mass="2.67968" diaginertia="0.0037 0.015 0.0167"/>
                    <joint name="r_forearm_roll_joint" class="arm_roll" axis="1 0 0"/>
                    <geom name="r_forearm_visual" class="visual" type="capsule" size="0.06" fromto="0.14 0 0 0.30 0 0" material="pr2_white"/>
                    <geom name="r_forearm" class="collision" type="capsule" size="0.06" fromto="0.14 0 0 0.30 0 0"/>
                    <site name="r_forearm_link" pos="0 0 0"/>
                    <body name="r_wrist_flex_link" pos="0.321 0 0" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.61402" diaginertia="0.00065 0.00065 0.0006"/>
                      <joint name="r_wrist_flex_joint" class="arm_small" axis="0 1 0" range="-2.18 0"/>
                      <geom name="r_wrist_flex_visual" class="visual" type="cylinder" size="0.035 0.035" zaxis="0 1 0" material="pr2_dark"/>
                      <geom name="r_wrist_flex" class="collision" type="cylinder" size="0.035 0.035" zaxis="0 1 0"/>
                      <body name="r_wrist_roll_link" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.1" diaginertia="0.0001 0.0001 0.0001"/>
                        <joint name="r_wrist_roll_joint" class="wrist_roll" axis="1 0 0"/>
                        <body name="r_gripper_palm_link" gravcomp="1">
                          <inertial pos="0.066 0 0" mass="0.58007" diaginertia="0.0005 0.0008 0.001"/>
                          <geom name="r_gripper_palm_visual" class="visual" size="0.0475 0.05 0.024" pos="0.0775 0 0" material="pr2_red"/>
                          <geom name="r_gripper_palm" class="collision" size="0.0475 0.05 0.024" pos="0.0775 0 0"/>
                          <site name="r_gripper_tool_frame" pos="0.18 0 0"/>
                          <body name="r_gripper_l_finger_link" gravcomp="1">
                            <inertial pos="0.16 0.015 0" mass="0.21545" diaginertia="0.0001 0.0001 0.0001"/>
                            <joint name="r_gripper_l_finger_joint" class="finger"/>
                            <geom name="r_gripper_l_finger_visual" class="visual" size="0.0175 0.006 0.01" pos="0.1425 0.019 0" material="pr2_dark"/>
                            <geom name="r_gripper_l_finger_tip_visual" class="visual" size="0.0225 0.005 0.011" pos="0.18 0.005 0" material="pr2_pad"/>
                            <geom name="r_gripper_l_finger" class="collision" size="0.0175 0.006 0.01" pos="0.1425 0.019 0"/>
                            <geom name="r_gripper_l_finger_tip_pad" class="finger_pad" size="0.0225 0.005 0.011" pos="0.18 0.005 0"/>
                            <site name="r_gripper_l_finger_tip_touch" type="box" size="0.0235 0.0065 0.012" pos="0.18 0.005 0"/>
                          </body>
                          <body name="r_gripper_r_finger_link" gravcomp="1">
                            <inertial pos="0.16 -0.015 0" mass="0.21545" diaginertia="0.0001 0.0001 0.0001"/>
                            <joint name="r_gripper_r_finger_joint" class="finger" axis="0 -1 0"/>
                            <geom name="r_gripper_r_finger_visual" class="visual" size="0.0175 0.006 0.01" pos="0.1425 -0.019 0" material="pr2_dark"/>
                            <geom name="r_gripper_r_finger_tip_visual" class="visual" size="0.0225 0.005 0.011" pos="0.18 -0.005 0" material="pr2_pad"/>
                            <geom name="r_gripper_r_finger" class="collision" size="0.0175 0.006 0.01" pos="0.1425 -0.019 0"/>
                            <geom name="r_gripper_r_finger_tip_pad" class="finger_pad" size="0.0225 0.005 0.011" pos="0.18 -0.005 0"/>
                            <site name="r_gripper_r_finger_tip_touch" type="box" size="0.0235 0.0065 0.012" pos="0.18 -0.005 0"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>

          <!-- Left arm: the right arm mirrored in y (shoulder-pan and upper-arm-roll limits mirrored). -->
          <body name="l_shoulder_pan_link" pos="0 0.188 0" gravcomp="1">
            <inertial pos="0 0 -0.1" mass="25.7993" diaginertia="0.866 0.874 0.274"/>
            <joint name="l_shoulder_pan_joint" class="arm_big" axis="0 0 1" range="-0.7146 2.2854"/>
            <geom name="l_shoulder_pan_visual" class="visual" type="cylinder" size="0.1 0.2" pos="0 0 -0.1" material="pr2_white"/>
            <geom name="l_shoulder_pan" class="collision" type="cylinder" size="0.1 0.2" pos="0 0 -0.1"/>
            <body name="l_shoulder_lift_link" pos="0.1 0 0" gravcomp="1">
              <inertial pos="0.02 0 0" mass="2.74988" diaginertia="0.0216 0.021 0.02"/>
              <joint name="l_shoulder_lift_joint" class="arm_big" axis="0 1 0" range="-0.5236 1.3963"/>
              <geom name="l_shoulder_lift_visual" class="visual" type="cylinder" size="0.08 0.06" zaxis="0 1 0" material="pr2_dark"/>
              <geom name="l_shoulder_lift" class="collision" type="cylinder" size="0.08 0.06" zaxis="0 1 0"/>
              <body name="l_upper_arm_roll_link" gravcomp="1">
                <inertial pos="0.21 0 0" mass="6.11769" diaginertia="0.0154 0.0747 0.0761"/>
                <joint name="l_upper_arm_roll_joint" class="arm_big" axis="1 0 0" range="-0.8 3.9"/>
                <geom name="l_upper_arm_visual" class="visual" type="capsule" size="0.075" fromto="0.12 0 0 0.38 0 0" material="pr2_white"/>
                <geom name="l_upper_arm" class="collision" type="capsule" size="0.075" fromto="0.12 0 0 0.38 0 0"/>
                <site name="l_upper_arm_link" pos="0 0 0"/>
                <body name="l_elbow_flex_link" pos="0.4 0 0" gravcomp="1">
                  <inertial pos="0.01 0 -0.012" mass="1.90327" diaginertia="0.0035 0.0042 0.0044"/>
                  <joint name="l_elbow_flex_joint" class="arm_big" axis="0 1 0" range="-2.3213 0"/>
                  <geom name="l_elbow_flex_visual" class="visual" type="cylinder" size="0.06 0.055" zaxis="0 1 0" material="pr2_dark"/>
                  <geom name="l_elbow_flex" class="collision" type="cylinder" size="0.06 0.055" zaxis="0 1 0"/>
                  <body name="l_forearm_roll_link" gravcomp="1">
                    <inertial pos="0.18 0 -0.009" mass="2.67968" diaginertia="0.0037 0.015 0.0167"/>
                    <joint name="l_forearm_roll_joint" class="arm_roll" axis="1 0 0"/>
                    <geom name="l_forearm_visual" class="visual" type="capsule" size="0.06" fromto="0.14 0 0 0.30 0 0" material="pr2_white"/>
                    <geom name="l_forearm" class="collision" type="capsule" size="0.06" fromto="0.14 0 0 0.30 0 0"/>
                    <site name="l_forearm_link" pos="0 0 0"/>
                    <body name="l_wrist_flex_link" pos="0.321 0 0" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.61402" diaginertia="0.00065 0.00065 0.0006"/>
                      <joint name="l_wrist_flex_joint" class="arm_small" axis="0 1 0" range="-2.18 0"/>
                      <geom name="l_wrist_flex_visual" class="visual" type="cylinder" size="0.035 0.035" zaxis="0 1 0" material="pr2_dark"/>
                      <geom name="l_wrist_flex" class="collision" type="cylinder" size="0.035 0.035" zaxis="0 1 0"/>
                      <body name="l_wrist_roll_link" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.1" diaginertia="0.0001 0.0001 0.0001"/>
                        <joint name="l_wrist_roll_joint" class="wrist_roll" axis="1 0 0"/>
                        <body name="l_gripper_palm_link" gravcomp="1">
                          <inertial pos="0.066 0 0" mass="0.58007" diaginertia="0.0005 0.0008 0.001"/>
                          <geom name="l_gripper_palm_visual" class="visual" size="0.0475 0.05 0.024" pos="0.0775 0 0" material="pr2_red"/>
                          <geom name="l_gripper_palm" class="collision" size="0.0475 0.05 0.024" pos="0.0775 0 0"/>
                          <site name="l_gripper_tool_frame" pos="0.18 0 0"/>
                          <body name="l_gripper_l_finger_link" gravcomp="1">
                            <inertial pos="0.16 0.015 0" mass="0.21545" diaginertia="0.0001 0.0001 0.0001"/>
                            <joint name="l_gripper_l_finger_joint" class="finger"/>
                            <geom name="l_gripper_l_finger_visual" class="visual" size="0.0175 0.006 0.01" pos="0.1425 0.019 0" material="pr2_dark"/>
                            <geom name="l_gripper_l_finger_tip_visual" class="visual" size="0.0225 0.005 0.011" pos="0.18 0.005 0" material="pr2_pad"/>
                            <geom name="l_gripper_l_finger" class="collision" size="0.0175 0.006 0.01" pos="0.1425 0.019 0"/>
                            <geom name="l_gripper_l_finger_tip_pad" class="finger_pad" size="0.0225 0.005 0.011" pos="0.18 0.005 0"/>
                            <site name="l_gripper_l_finger_tip_touch" type="box" size="0.0235 0.0065 0.012" pos="0.18 0.005 0"/>
                          </body>
                          <body name="l_gripper_r_finger_link" gravcomp="1">
                            <inertial pos="0.16 -0.015 0" mass="0.21545" diaginertia="0.0001 0.0001 0.0001"/>
                            <joint name="l_gripper_r_finger_joint" class="finger" axis="0 -1 0"/>
                            <geom name="l_gripper_r_finger_visual" class="visual" size="0.0175 0.006 0.01" pos="0.1425 -0.019 0" material="pr2_dark"/>
                            <geom name="l_gripper_r_finger_tip_visual" class="visual" size="0.0225 0.005 0.011" pos="0.18 -0.005 0" material="pr2_pad"/>
                            <geom name="l_gripper_r_finger" class="collision" size="0.0175 0.006 0.01" pos="0.1425 -0.019 0"/>
                            <geom name="l_gripper_r_finger_tip_pad" class="finger_pad" size="0.0225 0.005 0.011" pos="0.18 -0.005 0"/>
                            <site name="l_gripper_r_finger_tip_touch" type="box" size="0.0235 0.0065 0.012" pos="0.18 -0.005 0"/>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- Links that touch by construction (beyond MuJoCo's automatic parent-child filter). -->
    <exclude body1="base_link" body2="head_pan_link"/>
    <!-- The torso box reaches to 7 mm under the pan link: the real head clears its torso over
         its whole pan and tilt range, and the boxes would stop it at pan > 1 rad, tilt > 0.85. -->
    <exclude body1="torso_lift_link" body2="head_tilt_link"/>
    <exclude body1="torso_lift_link" body2="r_shoulder_lift_link"/>
    <exclude body1="torso_lift_link" body2="r_upper_arm_roll_link"/>
    <exclude body1="r_shoulder_pan_link" body2="r_upper_arm_roll_link"/>
    <exclude body1="r_shoulder_lift_link" body2="r_elbow_flex_link"/>
    <exclude body1="r_upper_arm_roll_link" body2="r_forearm_roll_link"/>
    <exclude body1="r_elbow_flex_link" body2="r_wrist_flex_link"/>
    <exclude body1="r_forearm_roll_link" body2="r_wrist_roll_link"/>
    <exclude body1="r_forearm_roll_link" body2="r_gripper_palm_link"/>
    <exclude body1="r_wrist_flex_link" body2="r_gripper_palm_link"/>
    <exclude body1="r_gripper_l_finger_link" body2="r_gripper_r_finger_link"/>
    <exclude body1="torso_lift_link" body2="l_shoulder_lift_link"/>
    <exclude body1="torso_lift_link" body2="l_upper_arm_roll_link"/>
    <exclude body1="l_shoulder_pan_link" body2="l_upper_arm_roll_link"/>
    <exclude body1="l_shoulder_lift_link" body2="l_elbow_flex_link"/>
    <exclude body1="l_upper_arm_roll_link" body2="l_forearm_roll_link"/>
    <exclude body1="l_elbow_flex_link" body2="l_wrist_flex_link"/>
    <exclude body1="l_forearm_roll_link" body2="l_wrist_roll_link"/>
    <exclude body1="l_forearm_roll_link" body2="l_gripper_palm_link"/>
    <exclude body1="l_wrist_flex_link" body2="l_gripper_palm_link"/>
    <exclude body1="l_gripper_l_finger_link" body2="l_gripper_r_finger_link"/>
  </contact>

  <tendon>
    <!-- The PR2's abstract gripper joint: the gap between the finger-tip pads (0-0.09 m). -->
    <fixed name="r_gripper_joint">
      <joint joint="r_gripper_l_finger_joint" coef="1"/>
      <joint joint="r_gripper_r_finger_joint" coef="1"/>
    </fixed>
    <fixed name="l_gripper_joint">
      <joint joint="l_gripper_l_finger_joint" coef="1"/>
      <joint joint="l_gripper_r_finger_joint" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- Parallel gripper: the two fingers move together, symmetric about the tool frame. -->
    <joint name="r_gripper_mimic" joint1="r_gripper_r_finger_joint" joint2="r_gripper_l_finger_joint" polycoef="0 1 0 0 0" solref="0.005 1"/>
    <joint name="l_gripper_mimic" joint1="l_gripper_r_finger_joint" joint2="l_gripper_l_finger_joint" polycoef="0 1 0 0 0" solref="0.005 1"/>
  </equality>

  <actuator>
    <velocity name="base_x_joint" class="pr2" joint="base_x_joint" kv="6000" ctrlrange="-1 1" forcerange="-3000 3000"/>
    <velocity name="base_y_joint" class="pr2" joint="base_y_joint" kv="6000" ctrlrange="-1 1" forcerange="-3000 3000"/>
    <velocity name="base_yaw_joint" class="pr2" joint="base_yaw_joint" kv="800" ctrlrange="-1.5 1.5" forcerange="-800 800"/>
    <position name="torso_lift_joint" class="pr2" joint="torso_lift_joint" kp="300000" forcerange="-10000 10000" inheritrange="1"/>
    <position name="head_pan_joint" class="pr2" joint="head_pan_joint" kp="60" forcerange="-15 15" inheritrange="1"/>
    <position name="head_tilt_joint" class="pr2" joint="head_tilt_joint" kp="100" forcerange="-18 18" inheritrange="1"/>
    <position name="r_shoulder_pan_joint" class="arm_big" joint="r_shoulder_pan_joint"/>
    <position name="r_shoulder_lift_joint" class="arm_big" joint="r_shoulder_lift_joint"/>
    <position name="r_upper_arm_roll_joint" class="arm_big" joint="r_upper_arm_roll_joint"/>
    <position name="r_elbow_flex_joint" class="arm_big" joint="r_elbow_flex_joint"/>
    <position name="r_forearm_roll_joint" class="arm_roll" joint="r_forearm_roll_joint"/>
    <position name="r_wrist_flex_joint" class="arm_small" joint="r_wrist_flex_joint"/>
    <position name="r_wrist_roll_joint" class="wrist_roll" joint="r_wrist_roll_joint"/>
    <position name="r_gripper_joint" class="pr2" tendon="r_gripper_joint" kp="3000" ctrlrange="0 0.09" forcerange="-100 100"/>
    <position name="l_shoulder_pan_joint" class="arm_big" joint="l_shoulder_pan_joint"/>
    <position name="l_shoulder_lift_joint" class="arm_big" joint="l_shoulder_lift_joint"/>
    <position name="l_upper_arm_roll_joint" class="arm_big" joint="l_upper_arm_roll_joint"/>
    <position name="l_elbow_flex_joint" class="arm_big" joint="l_elbow_flex_joint"/>
    <position name="l_forearm_roll_joint" class="arm_roll" joint="l_forearm_roll_joint"/>
    <position name="l_wrist_flex_joint" class="arm_small" joint="l_wrist_flex_joint"/>
    <position name="l_wrist_roll_joint" class="wrist_roll" joint="l_wrist_roll_joint"/>
    <position name="l_gripper_joint" class="pr2" tendon="l_gripper_joint" kp="3000" ctrlrange="0 0.09" forcerange="-100 100"/>
  </actuator>

  <sensor>
    <touch name="r_gripper_l_finger_tip_touch" site="r_gripper_l_finger_tip_touch"/>
    <touch name="r_gripper_r_finger_tip_touch" site="r_gripper_r_finger_tip_touch"/>
    <touch name="l_gripper_l_finger_tip_touch" site="l_gripper_l_finger_tip_touch"/>
    <touch name="l_gripper_r_finger_tip_touch" site="l_gripper_r_finger_tip_touch"/>
  </sensor>
  <keyframe>
    <!-- home: torso up, arms folded at the sides with the grippers forward (clear of the base and of
         the head camera's view at this tilt), grippers open to 0.08 m, head looking 0.5 rad down. -->
    <key name="home"
      qpos="0 0 0 0.33 0 0.5
            -1.567 -0.5 -2.169 -2.173 2.267 -0.823 -0.366 0.04 0.04
            1.567 -0.5 2.169 -2.173 -2.267 -0.823 0.366 0.04 0.04"
      ctrl="0 0 0 0.33 0 0.5
            -1.567 -0.5 -2.169 -2.173 2.267 -0.823 -0.366 0.08
            1.567 -0.5 2.169 -2.173 -2.267 -0.823 0.366 0.08"/>
  </keyframe>
</mujoco>
