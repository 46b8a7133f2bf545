<!--
  mHBP's Atlas-like humanoid, written for this project (not a copy of Boston Dynamics' or
  Cyberbotics' models). About 1.75 m and 91 kg, 26 position-controlled hinge joints named like
  the Webots Atlas motors, and the head sensors the thesis added (gyro, accelerometer, inertial
  unit, GPS, distance sensor, two eye cameras).

  The 26 motors (Webots Atlas names; Atlas joint ranges in radians, approximate):
    back   BackUbx                                  (BackLbz yaw and BackMby pitch folded away)
    neck   NeckAy
    legs   [LR]LegUhz [LR]LegMhx [LR]LegLhy [LR]LegKny [LR]LegUay [LR]LegLax
    arms   [LR]ArmUsy [LR]ArmShx [LR]ArmEly [LR]ArmElx [LR]ArmUwy [LR]ArmMwx
  Webots' Atlas has 28 motors; the thesis counts 26. Its logs move both wrist joints (ArmUwy,
  ArmMwx, written 'LArmUwly'/'LArmWx') and BackUbx but never BackLbz or BackMby, so those two
  lower-back joints are folded away: the back keeps its roll (BackUbx); the body still bends
  forward at the hips.

  Zero pose = Atlas's zero pose: standing, legs straight, arms straight out to the sides.
  Axes: x forward, y left, z up. Self-collision is off (limbs collide with the floor only), which
  keeps contact stable when an arm passes the torso.
-->
<mujoco model="atlas">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>
  <size memory="8M"/>
  <visual>
    <global offwidth="1280" offheight="960" azimuth="150" elevation="-15"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.7 0.9" rgb2="0.1 0.15 0.25" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.42 0.42 0.4" rgb2="0.28 0.3 0.32" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="shell" rgba="0.85 0.55 0.15 1"/>
    <material name="frame" rgba="0.25 0.25 0.28 1"/>
    <material name="visor" rgba="0.1 0.12 0.15 1"/>
  </asset>

  <default>
    <geom contype="1" conaffinity="0" condim="3" friction="1 0.005 0.0001" material="frame"/>
    <joint type="hinge" armature="0.05" damping="2" limited="true"/>
    <position forcelimited="true"/>
    <default class="leg">
      <joint armature="0.1" damping="5"/>
      <position kp="3000" kv="100" forcerange="-450 450"/>
    </default>
    <default class="back">
      <joint armature="0.1" damping="5"/>
      <position kp="3000" kv="100" forcerange="-400 400"/>
    </default>
    <default class="arm">
      <joint armature="0.04" damping="2"/>
      <position kp="400" kv="15" forcerange="-180 180"/>
    </default>
    <default class="wrist">
      <joint armature="0.02" damping="0.5"/>
      <position kp="60" kv="2" forcerange="-60 60"/>
    </default>
    <default class="neck">
      <joint armature="0.02" damping="1"/>
      <position kp="150" kv="5" forcerange="-60 60"/>
    </default>
  </default>

  <worldbody>
    <light name="sun" pos="1 -1 4" dir="-0.3 0.3 -1" directional="true" diffuse="0.7 0.7 0.7" castshadow="false"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="floor" contype="0" conaffinity="1"/>

    <body name="pelvis" pos="0 0 0.95">
      <freejoint name="root"/>
      <geom name="pelvis" type="box" size="0.11 0.15 0.07" mass="14" material="shell"/>
      <site name="pelvis" size="0.01"/>

      <geom name="waist" type="capsule" fromto="0 -0.07 0.1 0 0.07 0.1" size="0.07" mass="3"/>
      <body name="utorso" pos="0 0 0.15">
          <joint name="BackUbx" class="back" axis="1 0 0" range="-0.52 0.52"/>
          <geom name="chest" type="box" pos="0 0 0.21" size="0.14 0.18 0.2" mass="26" material="shell"/>
          <geom name="backpack" type="box" pos="-0.2 0 0.22" size="0.06 0.14 0.16" mass="2"/>

          <body name="head" pos="0 0 0.44">
            <joint name="NeckAy" class="neck" axis="0 1 0" range="-0.60 1.14"/>
            <geom name="neck" type="capsule" fromto="0 0 0 0 0 0.05" size="0.04" mass="0.5"/>
            <geom name="head" type="sphere" pos="0 0 0.12" size="0.11" mass="4.5"/>
            <geom name="visor" type="box" pos="0.085 0 0.13" size="0.03 0.08 0.04" mass="0.1" material="visor" contype="0"/>
            <site name="head" pos="0 0 0.12" size="0.01"/>
            <site name="imu" pos="0 0 0.12" size="0.01"/>
            <site name="rangefinder" pos="0.115 0 0.1" zaxis="1 0 -0.4" size="0.01"/>
            <camera name="LeftEye" pos="0.12 0.035 0.14" xyaxes="0 -1 0 0 0 1" fovy="70"/>
            <camera name="RightEye" pos="0.12 -0.035 0.14" xyaxes="0 -1 0 0 0 1" fovy="70"/>
          </body>

          <body name="l_uarm" pos="0 0.22 0.32">
            <joint name="LArmUsy" class="arm" axis="0 0.5 0.866" range="-1.96 1.96"/>
            <joint name="LArmShx" class="arm" axis="1 0 0" range="-1.57 1.57"/>
            <geom name="l_uarm" type="capsule" fromto="0 0.03 0 0 0.27 0" size="0.055" mass="2.8" material="shell"/>
            <body name="l_larm" pos="0 0.3 0">
              <joint name="LArmEly" class="arm" axis="0 1 0" range="0 3.14"/>
              <joint name="LArmElx" class="arm" axis="1 0 0" range="0 2.35"/>
              <geom name="l_larm" type="capsule" fromto="0 0.02 0 0 0.25 0" size="0.045" mass="1.8"/>
              <body name="l_hand" pos="0 0.28 0">
                <joint name="LArmUwy" class="wrist" axis="0 1 0" range="-1.57 1.57"/>
                <joint name="LArmMwx" class="wrist" axis="1 0 0" range="-1.18 1.18"/>
                <geom name="l_hand" type="box" pos="0 0.06 0" size="0.03 0.06 0.045" mass="0.7"/>
                <site name="left_hand" pos="0 0.08 0" size="0.015"/>
              </body>
            </body>
          </body>

          <body name="r_uarm" pos="0 -0.22 0.32">
            <joint name="RArmUsy" class="arm" axis="0 -0.5 0.866" range="-1.96 1.96"/>
            <joint name="RArmShx" class="arm" axis="1 0 0" range="-1.57 1.57"/>
            <geom name="r_uarm" type="capsule" fromto="0 -0.03 0 0 -0.27 0" size="0.055" mass="2.8" material="shell"/>
            <body name="r_larm" pos="0 -0.3 0">
              <joint name="RArmEly" class="arm" axis="0 1 0" range="0 3.14"/>
              <joint name="RArmElx" class="arm" axis="1 0 0" range="-2.35 0"/>
              <geom name="r_larm" type="capsule" fromto="0 -0.02 0 0 -0.25 0" size="0.045" mass="1.8"/>
              <body name="r_hand" pos="0 -0.28 0">
                <joint name="RArmUwy" class="wrist" axis="0 1 0" range="-1.57 1.57"/>
                <joint name="RArmMwx" class="wrist" axis="1 0 0" range="-1.18 1.18"/>
                <geom name="r_hand" type="box" pos="0 -0.06 0" size="0.03 0.06 0.045" mass="0.7"/>
                <site name="right_hand" pos="0 -0.08 0" size="0.015"/>
              </body>
            </body>
          </body>
        </body>

      <body name="l_uleg" pos="0 0.1 -0.05">
        <joint name="LLegUhz" class="leg" axis="0 0 1" range="-0.17 0.79"/>
        <joint name="LLegMhx" class="leg" axis="1 0 0" range="-0.52 0.52"/>
        <joint name="LLegLhy" class="leg" axis="0 1 0" range="-1.61 0.65"/>
        <geom name="l_uleg" type="capsule" fromto="0 0 -0.02 0 0 -0.38" size="0.075" mass="9.5" material="shell"/>
        <body name="l_lleg" pos="0 0 -0.42">
          <joint name="LLegKny" class="leg" axis="0 1 0" range="0 2.35"/>
          <geom name="l_lleg" type="capsule" fromto="0 0 -0.02 0 0 -0.36" size="0.06" mass="4.5"/>
          <body name="l_foot" pos="0 0 -0.4">
            <joint name="LLegUay" class="leg" axis="0 1 0" range="-1.0 0.7"/>
            <joint name="LLegLax" class="leg" axis="1 0 0" range="-0.8 0.8"/>
            <geom name="l_foot" type="box" pos="0.03 0 -0.055" size="0.13 0.07 0.025" mass="2"/>
          </body>
        </body>
      </body>

      <body name="r_uleg" pos="0 -0.1 -0.05">
        <joint name="RLegUhz" class="leg" axis="0 0 1" range="-0.79 0.17"/>
        <joint name="RLegMhx" class="leg" axis="1 0 0" range="-0.52 0.52"/>
        <joint name="RLegLhy" class="leg" axis="0 1 0" range="-1.61 0.65"/>
        <geom name="r_uleg" type="capsule" fromto="0 0 -0.02 0 0 -0.38" size="0.075" mass="9.5" material="shell"/>
        <body name="r_lleg" pos="0 0 -0.42">
          <joint name="RLegKny" class="leg" axis="0 1 0" range="0 2.35"/>
          <geom name="r_lleg" type="capsule" fromto="0 0 -0.02 0 0 -0.36" size="0.06" mass="4.5"/>
          <body name="r_foot" pos="0 0 -0.4">
            <joint name="RLegUay" class="leg" axis="0 1 0" range="-1.0 0.7"/>
            <joint name="RLegLax" class="leg" axis="1 0 0" range="-0.8 0.8"/>
            <geom name="r_foot" type="box" pos="0.03 0 -0.055" size="0.13 0.07 0.025" mass="2"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="BackUbx" joint="BackUbx" class="back" ctrlrange="-0.52 0.52"/>
    <position name="NeckAy" joint="NeckAy" class="neck" ctrlrange="-0.60 1.14"/>
    <position name="LLegUhz" joint="LLegUhz" class="leg" ctrlrange="-0.17 0.79"/>
    <position name="LLegMhx" joint="LLegMhx" class="leg" ctrlrange="-0.52 0.52"/>
    <position name="LLegLhy" joint="LLegLhy" class="leg" ctrlrange="-1.61 0.65"/>
    <position name="LLegKny" joint="LLegKny" class="leg" ctrlrange="0 2.35"/>
    <position name="LLegUay" joint="LLegUay" class="leg" ctrlrange="-1.0 0.7"/>
    <position name="LLegLax" joint="LLegLax" class="leg" ctrlrange="-0.8 0.8"/>
    <position name="RLegUhz" joint="RLegUhz" class="leg" ctrlrange="-0.79 0.17"/>
    <position name="RLegMhx" joint="RLegMhx" class="leg" ctrlrange="-0.52 0.52"/>
    <position name="RLegLhy" joint="RLegLhy" class="leg" ctrlrange="-1.61 0.65"/>
    <position name="RLegKny" joint="RLegKny" class="leg" ctrlrange="0 2.35"/>
    <position name="RLegUay" joint="RLegUay" class="leg" ctrlrange="-1.0 0.7"/>
    <position name="RLegLax" joint="RLegLax" class="leg" ctrlrange="-0.8 0.8"/>
    <position name="LArmUsy" joint="LArmUsy" class="arm" ctrlrange="-1.96 1.96"/>
    <position name="LArmShx" joint="LArmShx" class="arm" ctrlrange="-1.57 1.57"/>
    <position name="LArmEly" joint="LArmEly" class="arm" ctrlrange="0 3.14"/>
    <position name="LArmElx" joint="LArmElx" class="arm" ctrlrange="0 2.35"/>
    <position name="LArmUwy" joint="LArmUwy" class="wrist" ctrlrange="-1.57 1.57"/>
    <position name="LArmMwx" joint="LArmMwx" class="wrist" ctrlrange="-1.18 1.18"/>
    <position name="RArmUsy" joint="RArmUsy" class="arm" ctrlrange="-1.96 1.96"/>
    <position name="RArmShx" joint="RArmShx" class="arm" ctrlrange="-1.57 1.57"/>
    <position name="RArmEly" joint="RArmEly" class="arm" ctrlrange="0 3.14"/>
    <position name="RArmElx" joint="RArmElx" class="arm" ctrlrange="-2.35 0"/>
    <position name="RArmUwy" joint="RArmUwy" class="wrist" ctrlrange="-1.57 1.57"/>
    <position name="RArmMwx" joint="RArmMwx" class="wrist" ctrlrange="-1.18 1.18"/>
  </actuator>

  <sensor>
    <gyro name="InnerEarGyro" site="imu"/>
    <accelerometer name="Accelerometer" site="imu"/>
    <framequat name="InertialUnit" objtype="site" objname="imu"/>
    <framepos name="Gps" objtype="site" objname="imu"/>
    <rangefinder name="DistanceSensor" site="rangefinder"/>
  </sensor>
</mujoco>
