"""Generate ``ur5e.xml`` (robot-only MJCF) from the published UR5e parameters.

Run ``python envs_assets/generate_ur5e.py`` after changing a number; the test
``tests/robot/test_assets.py`` checks that the committed XML is in sync.

Every number below carries its source (see also ``envs_assets/README.md``):

[UR-DH]  Universal Robots, "DH parameters for calculations of kinematics and
         dynamics" (support article), UR5e column: DH table, link masses and
         centres of mass expressed in the DH frame of each link.
[UR-DESC] Universal_Robots_ROS2_Description, ``config/ur5e/physical_parameters.yaml``:
         inertia tensors about the centre of mass, axes parallel to the DH frame
         (the ``rotation`` entries of that file rotate the URDF link frame onto the
         DH frame), and the 0.138 m / 0.007 m shoulder/elbow offsets used for the
         link capsules.
[UR-DS]  UR5e technical specifications (data sheet): joint ranges, joint speed
         180 deg/s, joint torque limits 150/150/150/28/28/28 N m, reach 850 mm.
[R-2F85] Robotiq 2F-85 instruction manual: mass 0.925 kg, stroke 85 mm,
         height ~0.15 m from coupling to fingertip, body width ~0.075 m.

Frame convention: body ``link{i}`` is DH frame ``i-1`` rotated by the joint angle
``q_i`` about its z axis (standard DH: ``T_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``),
so every joint is a hinge about the local z axis at the body origin and body
``link{i+1}`` sits at ``(a_i, 0, d_i)`` with orientation ``Rx(alpha_i)``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

# [UR-DH] UR5e DH table (m, rad).
D = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
A = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
ALPHA = [np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0]
# [UR-DH] link masses (kg) and centres of mass in DH frame i (m).
MASS = [3.761, 8.058, 2.846, 1.37, 1.3, 0.365]
COM = [
    [0.0, -0.02561, 0.00193],
    [0.2125, 0.0, 0.11336],
    [0.15, 0.0, 0.0265],
    [0.0, -0.0018, 0.01634],
    [0.0, 0.0018, 0.01634],
    [0.0, 0.0, -0.001159],
]
# [UR-DESC] inertia tensors about the COM, DH-frame axes (kg m^2): xx, yy, zz, xy, xz, yz.
INERTIA = [
    [0.00700210, 0.00648091, 0.00657286, 0.00000073, -0.00001053, 0.00049994],
    [0.01505885, 0.33388086, 0.33247207, -0.00005400, 0.00000563, -0.00000181],
    [0.00399632, 0.07879254, 0.07848510, -0.00001365, 0.00137272, -0.00000660],
    [0.00165491, 0.00135962, 0.00126279, -0.00000282, -0.00000438, 0.00010157],
    [0.00135617, 0.00127827, 0.00096614, -0.00000274, 0.00000444, -0.00005048],
    [0.00018694, 0.00018908, 0.00025756, 0.00000006, -0.00000017, -0.00000092],
]
# [UR-DS] torque limits (N m) and joint ranges (rad). The elbow is limited to
# +-pi as in ur_description's joint_limits.yaml (self-collision).
TAU_MAX = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
RANGE = [2 * np.pi, 2 * np.pi, np.pi, 2 * np.pi, 2 * np.pi, 2 * np.pi]
# [UR-DS] joint speed limit 180 deg/s on every joint (rad/s). MuJoCo has no joint speed
# limit; it is stored as the custom numeric "joint_velocity_limit" (read by RobotModel and
# by the env's protective stop, hrc_gym/envs/protective_stop.py).
QD_MAX = [np.pi] * 6
# Chosen (see README): reflected rotor inertia of the strain-wave-geared joints
# (~1e-5 kg m^2 rotor x 101^2 for the size-3 joints, ~3e-6 x 101^2 wrists) and a
# small viscous friction.
ARMATURE = [0.1, 0.1, 0.1, 0.03, 0.03, 0.03]
DAMPING = [1.0, 1.0, 1.0, 0.2, 0.2, 0.2]

# Link capsules (the paper's p_r,i p_r,i+1, radius r_r,i): (body, end a, end b, radius),
# end points in the body frame. Offsets 0.138 (shoulder) and 0.007 (elbow) from
# [UR-DESC]; radii from the UR5e housing diameters (data-sheet drawing).
CAPSULES = [
    ("shoulder", 1, [0.0, 0.0, -0.02], [0.0, 0.0, 0.1625], 0.075),
    ("upper_arm", 2, [0.0, 0.0, 0.138], [-0.425, 0.0, 0.138], 0.06),
    ("forearm", 3, [0.0, 0.0, 0.007], [-0.3922, 0.0, 0.007], 0.05),
    ("wrist_1", 4, [0.0, 0.0, 0.0], [0.0, 0.0, 0.1333 - 0.02], 0.045),
    ("wrist_2", 5, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0997 - 0.02], 0.045),
    ("wrist_3", 6, [0.0, 0.0, -0.02], [0.0, 0.0, 0.0996], 0.045),
    ("gripper", 6, [0.0, 0.0, 0.0996 + 0.02], [0.0, 0.0, 0.0996 + 0.13], 0.05),
]

# [R-2F85] gripper: total 0.925 kg = body 0.825 + two fingers 0.05; TCP 0.145 m
# beyond the flange (between the finger pads); stroke 0.085 (0.0425 per finger).
GRIPPER_BODY_MASS = 0.825
FINGER_MASS = 0.05
TCP_OFFSET = 0.145
FINGER_STROKE = 0.0425


def _rx(alpha: float) -> np.ndarray:
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _quat_rx(alpha: float) -> list[float]:
    return [np.cos(alpha / 2), np.sin(alpha / 2), 0.0, 0.0]


def _fmt(v) -> str:
    return " ".join(f"{x:.10g}" for x in np.asarray(v, dtype=float).ravel())


def _inertial(i: int) -> str:
    """Inertial of link i+1 in its body frame (= DH frame i rotated by q)."""
    R = _rx(ALPHA[i])
    offset = np.array([A[i], 0.0, D[i]])
    pos = offset + R @ np.array(COM[i])
    xx, yy, zz, xy, xz, yz = INERTIA[i]
    I_dh = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    I_b = R @ I_dh @ R.T
    full = [I_b[0, 0], I_b[1, 1], I_b[2, 2], I_b[0, 1], I_b[0, 2], I_b[1, 2]]
    return f'<inertial pos="{_fmt(pos)}" mass="{MASS[i]}" fullinertia="{_fmt(full)}"/>'


def _capsule_xml(body: int, indent: str) -> str:
    out = []
    for name, b, pa, pb, r in CAPSULES:
        if b != body:
            continue
        # The gripper capsule encloses the fingers: drawn translucent so that they show.
        rgba = ' rgba="0.55 0.6 0.7 0.3"' if name == "gripper" else ""
        out.append(
            f'{indent}<geom name="{name}_capsule" class="capsule" fromto="{_fmt(pa)} {_fmt(pb)}" size="{r}"{rgba}/>'
        )
        out.append(f'{indent}<site name="{name}_a" class="capsule_end" pos="{_fmt(pa)}" size="{r}"/>')
        out.append(f'{indent}<site name="{name}_b" class="capsule_end" pos="{_fmt(pb)}" size="{r}"/>')
    return "\n".join(out)


def _gripper_xml(indent: str) -> str:
    f = D[5]  # flange is at z = d6 in body link6
    i2 = indent + "  "
    i3 = i2 + "  "
    gm = GRIPPER_BODY_MASS
    # Gripper body as a solid cylinder r=0.0375, h=0.09 plus palm; inertia of a cylinder.
    r, h = 0.0375, 0.09
    ixx = gm * (3 * r * r + h * h) / 12
    izz = gm * r * r / 2
    return f"""{indent}<site name="flange" pos="0 0 {f:.10g}" size="0.01" group="4"/>
{indent}<body name="gripper" pos="0 0 {f:.10g}">
{i2}<inertial pos="0 0 0.055" mass="{gm}" diaginertia="{ixx:.10g} {ixx:.10g} {izz:.10g}"/>
{i2}<geom class="gripper_visual" type="cylinder" size="0.0375 0.045" pos="0 0 0.045"/>
{i2}<geom class="gripper_visual" type="box" size="0.015 0.045 0.01" pos="0 0 0.1"/>
{i2}<site name="ee" pos="0 0 {TCP_OFFSET - 0:.10g}" size="0.008" rgba="1 0 0 1" group="2"/>
{i2}<body name="finger_left" pos="0 0 0.11">
{i3}<joint name="finger_left_joint" class="finger" axis="0 1 0"/>
{i3}<inertial pos="0 0.0 0.025" mass="{FINGER_MASS}" diaginertia="1.2e-5 1.2e-5 3e-6"/>
{i3}<geom name="finger_left_pad" class="finger_pad" pos="0 0.008 0.035"/>
{i2}</body>
{i2}<body name="finger_right" pos="0 0 0.11">
{i3}<joint name="finger_right_joint" class="finger" axis="0 -1 0"/>
{i3}<inertial pos="0 0.0 0.025" mass="{FINGER_MASS}" diaginertia="1.2e-5 1.2e-5 3e-6"/>
{i3}<geom name="finger_right_pad" class="finger_pad" pos="0 -0.008 0.035"/>
{i2}</body>
{indent}</body>"""


def build() -> str:
    # Nested bodies link1..link6.
    lines: list[str] = []
    indent = "    "
    for i in range(6):
        if i == 0:
            # Mounting yaw of pi so the standard UR home pose reaches toward +x.
            # (On link1, not on the joint-less base: Pinocchio's MJCF parser drops
            # the orientation of a joint-less root body.)
            pos, quat = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]
        else:
            pos, quat = [A[i - 1], 0.0, D[i - 1]], _quat_rx(ALPHA[i - 1])
        lines.append(f'{indent}<body name="link{i + 1}" pos="{_fmt(pos)}" quat="{_fmt(quat)}">')
        ind2 = indent + "  "
        lines.append(f"{ind2}{_inertial(i)}")
        lines.append(
            f'{ind2}<joint name="joint{i + 1}" class="{"size3" if i < 3 else "size1"}" '
            f'range="{-RANGE[i]:.10g} {RANGE[i]:.10g}" armature="{ARMATURE[i]}" damping="{DAMPING[i]}"/>'
        )
        cap = _capsule_xml(i + 1, ind2)
        if cap:
            lines.append(cap)
        if i == 5:
            lines.append(_gripper_xml(ind2))
        indent = ind2
    for i in reversed(range(6)):
        indent = indent[:-2]
        lines.append(f"{'    ' + '  ' * i}</body>")
    bodies = "\n".join(lines)
    motors = "\n".join(
        f'    <motor name="motor{i + 1}" joint="joint{i + 1}" ctrlrange="{-TAU_MAX[i]} {TAU_MAX[i]}" '
        f'forcerange="{-TAU_MAX[i]} {TAU_MAX[i]}"/>'
        for i in range(6)
    )
    return f"""<!-- GENERATED by envs_assets/generate_ur5e.py from published UR5e parameters; do not edit. -->
<mujoco model="ur5e">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="ur5e">
      <joint type="hinge" axis="0 0 1" limited="true"/>
      <default class="size3"/>
      <default class="size1"/>
      <default class="capsule">
        <geom type="capsule" contype="1" conaffinity="0" group="1" rgba="0.55 0.6 0.7 1" density="0" condim="1"/>
      </default>
      <default class="capsule_end">
        <site type="sphere" group="5" rgba="1 0.5 0 0.3"/>
      </default>
      <default class="gripper_visual">
        <geom contype="0" conaffinity="0" group="2" rgba="0.15 0.15 0.15 1" density="0"/>
      </default>
      <default class="finger">
        <joint type="slide" range="0 {FINGER_STROKE}" damping="5" armature="0.01" limited="true"/>
      </default>
      <default class="finger_pad">
        <geom type="box" size="0.008 0.006 0.025" contype="2" conaffinity="2" condim="4" friction="1.5 0.01 0.001" solref="0.004 1" rgba="0.3 0.3 0.3 1" density="0" priority="1"/>
      </default>
    </default>
  </default>
  <custom>
    <numeric name="joint_velocity_limit" data="{_fmt(QD_MAX)}"/>
  </custom>
  <worldbody>
    <body name="base" childclass="ur5e">
      <inertial pos="0 0 0.03" mass="4.0" diaginertia="0.00443333156 0.00443333156 0.0072"/>
      <geom name="base_visual" type="cylinder" size="0.075 0.045" pos="0 0 0.045" contype="0" conaffinity="0" group="2" rgba="0.55 0.6 0.7 1" density="0"/>
{bodies}
    </body>
  </worldbody>
  <actuator>
{motors}
    <position name="finger_left" joint="finger_left_joint" kp="400" ctrlrange="0 {FINGER_STROKE}" forcerange="-60 60"/>
    <position name="finger_right" joint="finger_right_joint" kp="400" ctrlrange="0 {FINGER_STROKE}" forcerange="-60 60"/>
  </actuator>
</mujoco>
"""


def main() -> None:
    out = Path(__file__).with_name("ur5e.xml")
    out.write_text(build())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
