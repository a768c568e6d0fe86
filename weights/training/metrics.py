"""Table 2's measures at the completion states (section 5.1.1).

HE, VE: angle between the eye-fingertip ray (EFRC) and the head-to-target
vector on the horizontal and on the sagittal projection of the root frame,
degrees. PE: fingertip-to-target distance, cm.
"""
import numpy as np

from body import Body
from features import horizontal, normalize, sagittal


def _angle_deg(a, b):
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)))


def pointing_errors(head, tip, target):
    ray, want = tip - head, target - head
    return (_angle_deg(horizontal(ray), horizontal(want)),
            _angle_deg(sagittal(ray), sagittal(want)))


def touching_error_cm(tip, target):
    return 100.0 * np.linalg.norm(tip - target, axis=-1)


def aim_straight_tip(height_m, target):
    """Baseline: the straight arm aimed from the shoulder at the target."""
    body = Body(height_m)
    return body.right_shoulder + body.arm_length * normalize(target - body.right_shoulder)
