#!/usr/bin/env python3
"""Writes test_rig.json: a rig with the proportions of deixis's default 1.70 m
skeleton (ik/default_skeleton.hpp) but unlike it in every other way, and
test_rig_long_arms.json, the same with other proportions (long arms and
fingers, short back, long neck), for tests/ik/test_rig_map.cpp:

- its own axes: right-handed, z up, x forward, y to the avatar's left,
  centimetres (a model point p in metres is 100 * (p_z, -p_x, p_y));
- its rest posture: a T-pose (the arms raised sideways about the shoulder joint),
  index fingers curled by 20 degrees;
- bone frames turned at random (every bone's rest rotation is arbitrary);
- bones deixis does not solve: a root at the floor, legs, an extra spine bone
  and an index metacarpal inside solved chains, twist, thumb and middle-finger
  bones, a jaw.

Plain Python (no numpy). Run from anywhere: python3 make_test_rig.py
"""
import json
import math
import os
import random

EYE_HEIGHT = 1.60  # the avatar root frame's origin above the floor (the eyes)

def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)

def qconj(q):
    return (-q[0], -q[1], -q[2], q[3])

def qrot(q, v):
    x, y, z, _ = qmul(qmul(q, (v[0], v[1], v[2], 0.0)), qconj(q))
    return (x, y, z)

def axis_angle(axis, deg):
    h = math.radians(deg) / 2
    n = math.sqrt(sum(a * a for a in axis))
    return tuple(a / n * math.sin(h) for a in axis) + (math.cos(h),)

def add(a, b): return tuple(x + y for x, y in zip(a, b))
def sub(a, b): return tuple(x - y for x, y in zip(a, b))
def scale(a, s): return tuple(x * s for x in a)

# Deixis joint positions at rest (default skeleton, 1.70 m), avatar root frame.
OFFSETS = [
    ("Hips", None, (0, -(EYE_HEIGHT - 0.95), -0.09)),
    ("Spine", "Hips", (0, 0.10, 0)), ("Spine1", "Spine", (0, 0.12, 0)), ("Spine2", "Spine1", (0, 0.13, 0)),
    ("Neck", "Spine2", (0, 0.15, 0)), ("Head", "Neck", (0, 0.15, 0.09)), ("HeadTop_End", "Head", (0, 0.11, -0.04)),
    ("RightShoulder", "Spine2", (0.03, 0.10, 0.02)), ("RightArm", "RightShoulder", (0.15, 0.01, -0.03)),
    ("RightForeArm", "RightArm", (0, -0.29, 0)), ("RightHand", "RightForeArm", (0, -0.25, 0)),
    ("RightHandIndex1", "RightHand", (-0.005, -0.095, 0.025)), ("RightHandIndex2", "RightHandIndex1", (0, -0.045, 0)),
    ("RightHandIndex3", "RightHandIndex2", (0, -0.026, 0)), ("RightHandIndex4", "RightHandIndex3", (0, -0.022, 0)),
]
def make(FILE, NAME, STRETCH):
    P = {}
    for name, parent, off in OFFSETS:
        P[name] = add(P[parent], scale(off, STRETCH.get(name, 1.0))) if parent else off
    for name in list(P):  # the left side: the mirror image
        if name.startswith("Right"):
            x, y, z = P[name]
            P["Left" + name[5:]] = (-x, y, z)

    # Rig bones: (name, parent, rest position in the deixis rest posture, model root frame).
    def mid(a, b, t=0.5): return add(P[a], scale(sub(P[b], P[a]), t))
    BONES = [("tr_root", None, (0, -EYE_HEIGHT, 0)), ("tr_pelvis", "tr_root", P["Hips"])]
    for s, sx in (("r", 1), ("l", -1)):
        hip = add(P["Hips"], (0.09 * sx, -0.05, 0))
        BONES += [("tr_thigh_" + s, "tr_pelvis", hip), ("tr_calf_" + s, "tr_thigh_" + s, add(hip, (0, -0.42, 0))),
                  ("tr_foot_" + s, "tr_calf_" + s, add(hip, (0, -0.84, 0.0)))]
    BONES += [("tr_spine_a", "tr_pelvis", P["Spine"]),
              ("tr_spine_b", "tr_spine_a", add(mid("Spine", "Spine1"), (0, 0, 0.005))),
              ("tr_spine_c", "tr_spine_b", P["Spine1"]), ("tr_chest", "tr_spine_c", P["Spine2"]),
              ("tr_neck", "tr_chest", P["Neck"]), ("tr_head", "tr_neck", P["Head"]),
              ("tr_head_end", "tr_head", P["HeadTop_End"]), ("tr_jaw", "tr_head", add(P["Head"], (0, -0.06, 0.03)))]
    for s, side, sx in (("r", "Right", 1), ("l", "Left", -1)):
        j = lambda n: side + n
        BONES += [("tr_clavicle_" + s, "tr_chest", P[j("Shoulder")]), ("tr_upperarm_" + s, "tr_clavicle_" + s, P[j("Arm")]),
                  ("tr_upperarm_twist_" + s, "tr_upperarm_" + s, mid(j("Arm"), j("ForeArm"))),
                  ("tr_forearm_" + s, "tr_upperarm_" + s, P[j("ForeArm")]), ("tr_hand_" + s, "tr_forearm_" + s, P[j("Hand")]),
                  ("tr_index_meta_" + s, "tr_hand_" + s, add(mid(j("Hand"), j("HandIndex1")), (0.004 * sx, 0, 0))),
                  ("tr_index1_" + s, "tr_index_meta_" + s, P[j("HandIndex1")]),
                  ("tr_index2_" + s, "tr_index1_" + s, P[j("HandIndex2")]),
                  ("tr_index3_" + s, "tr_index2_" + s, P[j("HandIndex3")]),
                  ("tr_index_tip_" + s, "tr_index3_" + s, P[j("HandIndex4")]),
                  ("tr_middle1_" + s, "tr_hand_" + s, add(P[j("Hand")], (0, -0.095, 0))),
                  ("tr_thumb1_" + s, "tr_hand_" + s, add(P[j("Hand")], (-0.01 * sx, -0.03, 0.03))),
                  ("tr_thumb2_" + s, "tr_thumb1_" + s, add(P[j("Hand")], (-0.01 * sx, -0.06, 0.045)))]

    # The rig's own rest posture: T-pose (about the upper-arm joint, z axis), fingers curled.
    parent_of = {n: p for n, p, _ in BONES}
    def below(n, a):
        while n:
            if n == a: return True
            n = parent_of[n]
        return False
    pos = {n: p for n, _, p in BONES}
    for s, sign in (("r", 1), ("l", -1)):
        curl = axis_angle((1, 0, 0), -20)  # -x swings a down-pointing bone forwards
        base = pos["tr_index1_" + s]
        for n in list(pos):
            if below(n, "tr_index1_" + s) and n != "tr_index1_" + s:
                pos[n] = add(base, qrot(curl, sub(pos[n], base)))
        t = axis_angle((0, 0, 1), 90 * sign)  # the hanging arm turned out sideways
        shoulder = pos["tr_upperarm_" + s]
        for n in list(pos):
            if below(n, "tr_upperarm_" + s) and n != "tr_upperarm_" + s:
                pos[n] = add(shoulder, qrot(t, sub(pos[n], shoulder)))

    def to_rig(p):  # model root frame (m) -> rig component space (cm): origin at the floor
        x, y, z = p
        y += EYE_HEIGHT
        return (100 * z, -100 * x, 100 * y)

    rng = random.Random(20231016)
    world = {}
    for n, _, _ in BONES:
        q = [rng.gauss(0, 1) for _ in range(4)]
        norm = math.sqrt(sum(c * c for c in q))
        world[n] = tuple(c / norm for c in q)

    out = []
    for n, parent, _ in BONES:
        p_rig = to_rig(pos[n])
        if parent is None:
            offset, local = p_rig, world[n]
        else:
            gp = world[parent]
            offset = qrot(qconj(gp), sub(p_rig, to_rig(pos[parent])))
            local = qmul(qconj(gp), world[n])
        out.append({"name": n, "parent": parent, "offset": [round(c, 7) for c in offset],
                    "rotation": [round(c, 9) for c in local]})

    doc = {"name": NAME}
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), FILE)
    with open(path, "w") as f:
        f.write("{\n")
        f.write('  "format": "deixis-rig",\n  "version": 1,\n  "name": %s,\n  "bones": [\n' % json.dumps(doc["name"]))
        f.write(",\n".join("    " + json.dumps(b) for b in out))
        f.write("\n  ]\n}\n")
    print("wrote", path, len(out), "bones")


make("test_rig.json", "deixis test rig (right-handed, z up, x forward, centimetres, T-pose, random bone frames)", {})
# Another body: long arms and fingers, a short back, a long neck. Its root joint
# (the pelvis) is placed so that the head stays at the eyes' height.
LONG = {"RightArm": 1.0, "RightForeArm": 1.15, "RightHand": 1.12, "RightHandIndex1": 1.2, "RightHandIndex2": 1.2,
        "RightHandIndex3": 1.2, "RightHandIndex4": 1.2, "RightShoulder": 1.1, "Spine": 0.9, "Spine1": 0.85,
        "Spine2": 0.9, "Neck": 1.2}
make("test_rig_long_arms.json", "deixis test rig, other proportions (long arms and fingers, short back, long neck)", LONG)
