#!/usr/bin/env python3
"""Writes models/baxter/baxter.urdf: the whole dual-arm Baxter with electric
grippers, from the numbers in reference/baxter-facts.md (Rethink Robotics'
public description, release 1.2.0, and its electric gripper).

Python 3 standard library only. Run from anywhere:

    python3 models/baxter/make_urdf.py [--out PATH]

What it models
- base -> torso (identity), torso -> <arm>_arm_mount, the seven arm joints
  s0 s1 e0 e1 w0 w1 w2 (revolute about local z, the facts' origins, limits,
  velocity, effort, damping 0.7, friction 0), the fixed wrist -> hand joint.
- The electric gripper, extended narrow fingers (0.1127 m) with paddle tips,
  fingers in slot 2, the same gripper as models/baxter/gripper.json:
  hand -> <arm>_gripper_base (z +0.025), two prismatic fingers along y (the
  r finger mimics the l finger, multiplier -1), paddle tips fixed to the
  fingers, and the endpoint frame <arm>_gripper at z 0.1327 from the
  gripper base (= hand * T_hand_grasp of gripper.json, the grasp frame).
- Collision geometry: the facts' primitive cylinders and boxes. Visual =
  collision. Masses are the facts'; every inertia tensor is computed from the
  link's primitive collision shape as a solid of uniform density (solid
  cylinder / solid box formulas) about the shape's centre, not taken from the
  original meshes.

Finger convention (slot 2): q = 0 is closed (pads 0.016 m apart), q = 0.020833
fully open (0.0577 m); opening = 0.016 + 2 q. The l finger sits on the -y
side of the gripper base and opens towards -y (axis 0 -1 0, q in
[0, 0.020833]); the r finger sits on +y, mimics with multiplier -1 about the
same axis, so it moves towards +y by the same amount.
"""
from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

HERE = Path(__file__).resolve().parent
ARMS = ("left", "right")
PI_2 = 1.57079632679

# ---- torso to arm mounts (facts) ---------------------------------------------
ARM_MOUNTS = {
    "left": ((0.024645, 0.219645, 0.118588), (0.0, 0.0, 0.7854)),
    "right": ((0.024645, -0.219645, 0.118588), (0.0, 0.0, -0.7854)),
}

# Torso: not in the facts' collision list; a box around Baxter's torso below
# and behind the shoulders, clear of the arm mounts (|y| < 0.18 < 0.2196).
# 35.3 kg is a plausible mass for Baxter's torso (the public description
# gives about 35 kg).
TORSO_BOX = (0.30, 0.36, 0.70)        # x y z edge lengths (m)
TORSO_BOX_CENTRE = (-0.06, 0.0, -0.25)  # in the torso frame (m)
TORSO_MASS = 35.3                     # kg

# ---- arm joints (facts; identical for both arms) --------------------------
# name, parent suffix, child suffix, xyz, rpy, lower, upper, velocity, effort
ARM_JOINTS = [
    ("s0", "arm_mount", "upper_shoulder", (0.055695, 0.0, 0.011038), (0.0, 0.0, 0.0),
     -1.70167993878, 1.70167993878, 1.5, 50.0),
    ("s1", "upper_shoulder", "lower_shoulder", (0.069, 0.0, 0.27035), (-PI_2, 0.0, 0.0),
     -2.147, 1.047, 1.5, 50.0),
    ("e0", "lower_shoulder", "upper_elbow", (0.102, 0.0, 0.0), (PI_2, 0.0, PI_2),
     -3.05417993878, 3.05417993878, 1.5, 50.0),
    ("e1", "upper_elbow", "lower_elbow", (0.069, 0.0, 0.26242), (-PI_2, -PI_2, 0.0),
     -0.05, 2.618, 1.5, 50.0),
    ("w0", "lower_elbow", "upper_forearm", (0.10359, 0.0, 0.0), (1.5708, 0.0, 1.5708),
     -3.059, 3.059, 4.0, 15.0),
    ("w1", "upper_forearm", "lower_forearm", (0.01, 0.0, 0.2707), (-1.5708, -1.5708, 0.0),
     -1.57079632679, 2.094, 4.0, 15.0),
    ("w2", "lower_forearm", "wrist", (0.115975, 0.0, 0.0), (1.5708, 0.0, 1.5708),
     -3.059, 3.059, 4.0, 15.0),
]
WRIST_TO_HAND = (0.0, 0.0, 0.11355)
JOINT_DAMPING = 0.7
JOINT_FRICTION = 0.0

# link suffix: mass (kg), collision cylinder radius (m), length (m), centre z (m)
ARM_LINKS = {
    "upper_shoulder": (5.70044, 0.06, 0.2722, 0.1361),
    "lower_shoulder": (3.22698, 0.06, 0.12, 0.0),
    "upper_elbow": (4.31272, 0.06, 0.107, -0.0535),
    "lower_elbow": (2.07206, 0.06, 0.10, 0.0),
    "upper_forearm": (2.24665, 0.06, 0.088, -0.044),
    "lower_forearm": (1.60979, 0.06, 0.10, 0.0),
    "wrist": (0.35093, 0.06, 0.165, 0.0),
    "hand": (0.19125, 0.04, 0.0464, -0.0232),
}

# ---- electric gripper (facts), extended narrow fingers, slot 2 ------------
SLOT = 2
FINGER_LENGTH = 0.1127
HAND_TO_GRIPPER_BASE = 0.025
GRIPPER_BASE_TO_ENDPOINT = FINGER_LENGTH + 0.02  # 0.1327
FINGER_TRAVEL = 0.020833
FINGER_EFFORT = 20.0
FINGER_VELOCITY = 5.0
L_SLOT_OFFSET = (SLOT - 1) * 0.0095 - 0.011   # -0.0015 for slot 2
R_SLOT_OFFSET = -(SLOT - 1) * 0.0095 + 0.011  # +0.0015 for slot 2
WIDTH_CLOSED = 0.016                          # pad gap at q = 0 (m)
GRIPPER_BASE_MASS, GRIPPER_BASE_R, GRIPPER_BASE_L = 0.3, 0.029, 0.1
FINGER_MASS, FINGER_BOX = 0.02, (0.01, 0.0135, FINGER_LENGTH)
TIP_MASS, TIP_BOX = 0.01, (0.042, 0.0065, 0.037)


def fmt(values: Sequence[float]) -> str:
    out = []
    for v in values:
        s = f"{v:.12g}"
        out.append("0" if s in ("-0", "0") else s)
    return " ".join(out)


# ---- inertia of primitive solids ---------------------------------------------
Inertia = tuple[float, float, float]  # ixx iyy izz about the centre, shape axes


def cylinder_inertia(m: float, r: float, length: float, axis: str = "z") -> Inertia:
    """Solid cylinder of mass m, radius r, length L about its centre."""
    radial = m * (3.0 * r * r + length * length) / 12.0
    axial = m * r * r / 2.0
    if axis == "z":
        return (radial, radial, axial)
    if axis == "y":
        return (radial, axial, radial)
    return (axial, radial, radial)


def box_inertia(m: float, size: Sequence[float]) -> Inertia:
    """Solid box of mass m with edge lengths (x, y, z) about its centre."""
    x, y, z = size
    return (m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0)


# ---- XML writers -------------------------------------------------------------
def origin(xyz: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> str:
    return f'<origin xyz="{fmt(xyz)}" rpy="{fmt(rpy)}"/>'


def inertial(mass: float, com: Sequence[float], inertia: Inertia, comment: str) -> list[str]:
    ixx, iyy, izz = inertia
    return [
        f"    <inertial>  <!-- {comment} -->",
        f"      {origin(com)}",
        f'      <mass value="{fmt([mass])}"/>',
        f'      <inertia ixx="{fmt([ixx])}" ixy="0" ixz="0" iyy="{fmt([iyy])}" iyz="0" izz="{fmt([izz])}"/>',
        "    </inertial>",
    ]


def shape(geometry: str, xyz: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0),
          material: str | None = None) -> list[str]:
    lines: list[str] = []
    for tag in ("visual", "collision"):
        lines.append(f"    <{tag}>")
        lines.append(f"      {origin(xyz, rpy)}")
        lines.append(f"      <geometry>{geometry}</geometry>")
        if tag == "visual" and material:
            lines.append(f'      <material name="{material}"/>')
        lines.append(f"    </{tag}>")
    return lines


def cylinder(r: float, length: float) -> str:
    return f'<cylinder radius="{fmt([r])}" length="{fmt([length])}"/>'


def box(size: Sequence[float]) -> str:
    return f'<box size="{fmt(size)}"/>'


def link(name: str, body: Sequence[str] = ()) -> list[str]:
    if not body:
        return [f'  <link name="{name}"/>']
    return [f'  <link name="{name}">', *body, "  </link>"]


def fixed_joint(name: str, parent: str, child: str, xyz: Sequence[float],
                rpy: Sequence[float] = (0.0, 0.0, 0.0)) -> list[str]:
    return [
        f'  <joint name="{name}" type="fixed">',
        f"    {origin(xyz, rpy)}",
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        "  </joint>",
    ]


def moving_joint(name: str, kind: str, parent: str, child: str, xyz: Sequence[float],
                 rpy: Sequence[float], axis: Sequence[float], lower: float, upper: float,
                 effort: float, velocity: float, mimic: tuple[str, float] | None = None) -> list[str]:
    lines = [
        f'  <joint name="{name}" type="{kind}">',
        f"    {origin(xyz, rpy)}",
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f'    <axis xyz="{fmt(axis)}"/>',
        f'    <limit lower="{fmt([lower])}" upper="{fmt([upper])}" '
        f'effort="{fmt([effort])}" velocity="{fmt([velocity])}"/>',
        f'    <dynamics damping="{fmt([JOINT_DAMPING])}" friction="{fmt([JOINT_FRICTION])}"/>',
    ]
    if mimic:
        lines.append(f'    <mimic joint="{mimic[0]}" multiplier="{fmt([mimic[1]])}" offset="0"/>')
    lines.append("  </joint>")
    return lines


# ---- the robot ---------------------------------------------------------------
def arm(side: str) -> list[str]:
    p = f"{side}_"
    out: list[str] = [f"  <!-- ===== {side} arm ===== -->"]
    xyz, rpy = ARM_MOUNTS[side]
    out += link(p + "arm_mount")
    out += fixed_joint(p + "torso_arm_mount", "torso", p + "arm_mount", xyz, rpy)

    for name, parent, child, jxyz, jrpy, lo, hi, vel, eff in ARM_JOINTS:
        mass, r, length, zc = ARM_LINKS[child]
        body = inertial(mass, (0, 0, zc), cylinder_inertia(mass, r, length),
                        f"solid cylinder r {r} L {length}")
        body += shape(cylinder(r, length), (0, 0, zc), material="baxter_red")
        out += link(p + child, body)
        out += moving_joint(p + name, "revolute", p + parent, p + child, jxyz, jrpy,
                            (0, 0, 1), lo, hi, eff, vel)

    mass, r, length, zc = ARM_LINKS["hand"]
    body = inertial(mass, (0, 0, zc), cylinder_inertia(mass, r, length), f"solid cylinder r {r} L {length}")
    body += shape(cylinder(r, length), (0, 0, zc), material="baxter_dark")
    out += link(p + "hand", body)
    out += fixed_joint(p + "hand", p + "wrist", p + "hand", WRIST_TO_HAND)
    out += gripper(side)
    return out


def gripper(side: str) -> list[str]:
    p = f"{side}_gripper"
    out: list[str] = [f"  <!-- {side} electric gripper: extended narrow fingers, paddle tips, slot {SLOT} -->"]
    # Base: cylinder r 0.029, L 0.1 with its axis along y (rpy: rotate z onto y).
    along_y = (PI_2, 0.0, 0.0)
    body = inertial(GRIPPER_BASE_MASS, (0, 0, 0),
                    cylinder_inertia(GRIPPER_BASE_MASS, GRIPPER_BASE_R, GRIPPER_BASE_L, axis="y"),
                    f"solid cylinder r {GRIPPER_BASE_R} L {GRIPPER_BASE_L} along y")
    body += shape(cylinder(GRIPPER_BASE_R, GRIPPER_BASE_L), (0, 0, 0), along_y, material="baxter_dark")
    out += link(p + "_base", body)
    out += fixed_joint(p + "_base", f"{side}_hand", p + "_base", (0, 0, HAND_TO_GRIPPER_BASE))

    # Fingers. In each finger frame the pad face plane (the inner face of the
    # finger and tip boxes) lies at |y| = face, so that the pads are
    # WIDTH_CLOSED apart at q = 0.
    primary = p + "_l_finger_joint"
    for finger, sign, offset in (("l", -1.0, L_SLOT_OFFSET), ("r", 1.0, R_SLOT_OFFSET)):
        face = WIDTH_CLOSED / 2.0 - abs(offset)
        name = f"{p}_{finger}_finger"
        fy = sign * (face + FINGER_BOX[1] / 2.0)
        centre = (0.0, fy, FINGER_LENGTH / 2.0)
        body = inertial(FINGER_MASS, centre, box_inertia(FINGER_MASS, FINGER_BOX),
                        f"solid box {fmt(FINGER_BOX)}")
        body += shape(box(FINGER_BOX), centre, material="baxter_grey")
        out += link(name, body)
        if finger == "l":
            out += moving_joint(primary, "prismatic", p + "_base", name, (0, offset, 0.02), (0, 0, 0),
                                (0, -1, 0), 0.0, FINGER_TRAVEL, FINGER_EFFORT, FINGER_VELOCITY)
        else:
            out += moving_joint(name + "_joint", "prismatic", p + "_base", name, (0, offset, 0.02), (0, 0, 0),
                                (0, -1, 0), -FINGER_TRAVEL, 0.0, FINGER_EFFORT, FINGER_VELOCITY,
                                mimic=(primary, -1.0))
        # Paddle tip: frame at the centre of the tip's outer end (z = fingertip),
        # box reaching 0.037 back along -z, inner face on the pad face plane.
        tip = f"{p}_{finger}_finger_tip"
        tip_y = sign * (face + TIP_BOX[1] / 2.0)
        tip_centre = (0.0, 0.0, -TIP_BOX[2] / 2.0)
        body = inertial(TIP_MASS, tip_centre, box_inertia(TIP_MASS, TIP_BOX), f"solid box {fmt(TIP_BOX)}")
        body += shape(box(TIP_BOX), tip_centre, material="baxter_black")
        out += link(tip, body)
        out += fixed_joint(tip + "_joint", name, tip, (0.0, tip_y, FINGER_LENGTH))

    # Endpoint (grasp) frame: the fingertips' centre, +z the approach direction.
    out += link(p)
    out += fixed_joint(p + "_endpoint", p + "_base", p, (0, 0, GRIPPER_BASE_TO_ENDPOINT))
    return out


def robot() -> str:
    lines: list[str] = [
        '<?xml version="1.0"?>',
        "<!-- Generated by models/baxter/make_urdf.py from reference/baxter-facts.md; do not edit. -->",
        "<!-- Collision = visual = primitive shapes. Inertias are computed from those primitive",
        "     collision shapes as uniform solids (solid cylinder / solid box formulas). -->",
        '<robot name="baxter">',
        '  <material name="baxter_red"><color rgba="0.55 0.08 0.08 1"/></material>',
        '  <material name="baxter_dark"><color rgba="0.2 0.2 0.2 1"/></material>',
        '  <material name="baxter_grey"><color rgba="0.6 0.6 0.6 1"/></material>',
        '  <material name="baxter_black"><color rgba="0.05 0.05 0.05 1"/></material>',
        '  <material name="baxter_torso"><color rgba="0.3 0.3 0.32 1"/></material>',
    ]
    lines += link("base")
    body = inertial(TORSO_MASS, TORSO_BOX_CENTRE, box_inertia(TORSO_MASS, TORSO_BOX),
                    f"solid box {fmt(TORSO_BOX)}; plausible mass")
    body += shape(box(TORSO_BOX), TORSO_BOX_CENTRE, material="baxter_torso")
    lines += link("torso", body)
    lines += fixed_joint("torso_t0", "base", "torso", (0, 0, 0))
    for side in ARMS:
        lines += arm(side)
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE / "baxter.urdf", help="URDF to write")
    args = parser.parse_args()
    text = robot()
    tmp = args.out.with_suffix(args.out.suffix + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
