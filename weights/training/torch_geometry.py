"""Output-vector geometry in torch (differentiable), mirroring features.py.

Output layout (shared/docs/model-and-features.md): head 6D (0-5), head
position (6-8), hand 6D (9-14), hand position (15-17), fingertip in the hand
frame (18-20); root frame, metres.
"""
import torch

POSITION_COLUMNS = [6, 7, 8, 15, 16, 17]
ROTATION_COLUMNS = [0, 1, 2, 3, 4, 5, 9, 10, 11, 12, 13, 14]


def _unit(v):
    return v / v.norm(dim=-1, keepdim=True).clamp_min(1e-9)


def tip_from_output_t(y):
    """Root-frame fingertip = R_hand y[18:21] + y[15:18], R_hand = (u x f, u, f) not orthonormalised."""
    f = _unit(y[..., 9:12])
    u = _unit(y[..., 12:15])
    r = torch.cross(u, f, dim=-1)
    t = y[..., 18:21]
    return r * t[..., 0:1] + u * t[..., 1:2] + f * t[..., 2:3] + y[..., 15:18]
