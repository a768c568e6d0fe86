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


def _sa_horizontal(a, b):
    """SA(horizontal(a), horizontal(b), +y) as atan2 (features.signed_angle, differentiable)."""
    return torch.atan2(a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2], a[..., 0] * b[..., 0] + a[..., 2] * b[..., 2])


def _sa_sagittal(a, b):
    """SA(sagittal(a), sagittal(b), +x)."""
    return torch.atan2(a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2])


def _to_x_horizontal(a):
    """Unsigned angle of horizontal(a) to +x."""
    return torch.atan2(a[..., 2].abs(), a[..., 0])


def _to_neg_y_sagittal(a):
    """Unsigned angle of sagittal(a) to -y."""
    return torch.atan2(a[..., 2].abs(), -a[..., 1])


def angle_features_t(head_pos, head_forward, tip, target):
    """The 12 angles a0..a11 of features.input_rows, in torch and differentiable.

    Written with atan2 of unnormalised projections, which equals the arccos form
    for any vectors with a non-zero projection and has finite gradients.
    """
    t, i, f = target - head_pos, tip - head_pos, head_forward
    return torch.stack([
        _sa_horizontal(t, f), _sa_sagittal(t, f),
        _sa_horizontal(t, i), _sa_sagittal(t, i),
        _sa_horizontal(f, i), _sa_sagittal(f, i),
        _to_x_horizontal(t), _to_neg_y_sagittal(t),
        _to_x_horizontal(i), _to_neg_y_sagittal(i),
        _to_x_horizontal(f), _to_neg_y_sagittal(f)], dim=-1)


def avatar_row_from_output_t(y, target, pos_scale, target_features):
    """The avatar's input row [..., 16] from its own output y (features.avatar_row_from_output).

    pos_scale [...]: multiplies the output's positions into the avatar's own
    (height / 1.70 for pointing, 1 for touching); target_features [..., 4]:
    theta, phi, d and the scale input, which depend on the target only.
    """
    s = pos_scale.unsqueeze(-1)
    angles = angle_features_t(y[..., 6:9] * s, y[..., 0:3], tip_from_output_t(y) * s, target)
    return torch.cat([angles, target_features], dim=-1)
