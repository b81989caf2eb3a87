<!-- hrc_gym scene: UR5e (ur5e.xml) on a table, blocks, and a simulated human hand.
     Collision bits: 1 = robot capsules (only meet the hand through the explicit <pair>s below),
     2 = objects (finger pads, blocks, table). The hand has contype=conaffinity=0 so that its
     contacts with the robot come only from the pairs, whose solref the env sets every step to
     the body region's physical stiffness k, and whose solimp it sets to impedance 0.01 so that
     the contact is a spring F = k delta under a sustained push too (see hrc_gym/envs/contact_model.py). -->
<mujoco model="hrc_scene">
  <include file="ur5e.xml"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.62 0.7" rgb2="0.15 0.17 0.2" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.28 0.32" rgb2="0.3 0.33 0.37" width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="wood" rgba="0.72 0.55 0.38 1"/>
    <material name="skin" rgba="0.95 0.75 0.62 0.9"/>
  </asset>
  <custom>
    <!-- Static obstacles: geoms (boxes or planes) the safety filters keep every link capsule
         away from (hrc_gym/safety/environment.py); space-separated geom names. -->
    <text name="static_obstacles" data="table"/>
  </custom>
  <worldbody>
    <light name="top" pos="0.4 0 2.0" dir="0 0 -1"/>
    <!-- Cameras (documented in the env manual, hrc_gym/envs/manual.py): "side" frames the work cell
         (table, robot, the hand's workspace); "contact" follows the gripper, where most hand-robot
         contacts happen; "front" looks along -x at the robot. -->
    <camera name="side" pos="1.45 -1.0 0.85" xyaxes="0.674 0.738 0 -0.284 0.260 0.923" fovy="50"/>
    <camera name="contact" mode="targetbody" target="gripper" pos="0.95 -0.5 0.5" fovy="40"/>
    <camera name="front" pos="1.9 0 0.7" xyaxes="0 1 0 -0.3 0 0.95"/>
    <geom name="floor" type="plane" size="3 3 0.1" pos="0 0 -0.75" material="floor" contype="0" conaffinity="0"/>
    <geom name="table" type="box" size="0.5 0.75 0.02" pos="0.35 0 -0.02" material="wood" contype="2" conaffinity="2" friction="0.8 0.01 0.001"/>
    <body name="block0" pos="0.45 -0.30 0.02">
      <freejoint name="block0"/>
      <geom name="block0" type="box" size="0.02 0.02 0.02" mass="0.1" rgba="0.85 0.3 0.2 1" contype="2" conaffinity="2" condim="4" friction="1 0.01 0.001"/>
    </body>
    <body name="block1" pos="0.50 -0.35 0.02">
      <freejoint name="block1"/>
      <geom name="block1" type="box" size="0.02 0.02 0.02" mass="0.1" rgba="0.2 0.6 0.3 1" contype="2" conaffinity="2" condim="4" friction="1 0.01 0.001"/>
    </body>
    <body name="block2" pos="0.40 -0.35 0.02">
      <freejoint name="block2"/>
      <geom name="block2" type="box" size="0.02 0.02 0.02" mass="0.1" rgba="0.2 0.35 0.8 1" contype="2" conaffinity="2" condim="4" friction="1 0.01 0.001"/>
    </body>
    <!-- The human hand (body at the origin so that the slide qpos IS the world position): a dynamic sphere (r_h, m_h = 5.6 kg, paper Table I), gravity-compensated
         (the arm carries it), moved only by the drive force the env applies. -->
    <body name="hand" pos="0 0 0" gravcomp="1">
      <joint name="hand_x" type="slide" axis="1 0 0" damping="0"/>
      <joint name="hand_y" type="slide" axis="0 1 0" damping="0"/>
      <joint name="hand_z" type="slide" axis="0 0 1" damping="0"/>
      <geom name="hand" type="sphere" size="0.05" mass="5.6" material="skin" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <contact>
    <pair name="hand_shoulder" geom1="hand" geom2="shoulder_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
    <pair name="hand_upper_arm" geom1="hand" geom2="upper_arm_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
    <pair name="hand_forearm" geom1="hand" geom2="forearm_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
    <pair name="hand_wrist_1" geom1="hand" geom2="wrist_1_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
    <pair name="hand_wrist_2" geom1="hand" geom2="wrist_2_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
    <pair name="hand_wrist_3" geom1="hand" geom2="wrist_3_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
    <pair name="hand_gripper" geom1="hand" geom2="gripper_capsule" condim="1" solref="-1000 0" solimp="0.99 0.99 0.001"/>
  </contact>
  <equality>
    <!-- Grasp assist (documented in envs_assets/README.md): activated by the env when the
         gripper command u = 1 and a block lies between the finger pads. -->
    <weld name="grasp_block0" body1="gripper" body2="block0" active="false" solref="0.01 1"/>
    <weld name="grasp_block1" body1="gripper" body2="block1" active="false" solref="0.01 1"/>
    <weld name="grasp_block2" body1="gripper" body2="block2" active="false" solref="0.01 1"/>
    <!-- Handover: when the gripper opens while the hand holds the EE, the block goes to the hand. -->
    <weld name="hand_block0" body1="hand" body2="block0" active="false" solref="0.01 1"/>
    <weld name="hand_block1" body1="hand" body2="block1" active="false" solref="0.01 1"/>
    <weld name="hand_block2" body1="hand" body2="block2" active="false" solref="0.01 1"/>
  </equality>
</mujoco>
