"""Upper-body proportions of a standing person, scaled with height.

Root frame of the person (origin at the eyes in the upright default posture).
Proportions are those of a 170 cm adult (eye height about 0.94 h, shoulder
about 0.82 h, shoulder-to-fingertip about 0.44 h) and scale linearly with h.
"""
from dataclasses import dataclass

import numpy as np

REFERENCE_HEIGHT_M = 1.70


@dataclass(frozen=True)
class Body:
    height_m: float

    @property
    def s(self):
        return self.height_m / REFERENCE_HEIGHT_M

    @property
    def neck_pivot(self):
        # The head turns about the upper neck, behind and below the eyes.
        return np.array([0.0, -0.11, -0.07]) * self.s

    @property
    def eye_offset(self):
        return -self.neck_pivot

    @property
    def right_shoulder(self):
        return np.array([0.19, -0.22, -0.06]) * self.s

    @property
    def arm_length(self):
        """Shoulder to index fingertip, arm straight."""
        return 0.75 * self.s

    @property
    def tip_in_hand(self):
        """Index fingertip in the wrist's frame (columns r, u, f): along the right
        axis, as in the official checkpoints' outputs (ik/README.md)."""
        return np.array([0.165, -0.015, 0.0]) * self.s

    @property
    def rest_tip(self):
        """Fingertip with the arm hanging at the side."""
        return self.right_shoulder + np.array([0.04, -0.69, 0.07]) * self.s
