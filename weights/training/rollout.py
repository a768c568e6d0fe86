"""Autoregressive retargeting in PyTorch, as the engine does it (spec section
"Windows and the autoregressive avatar"); used for the MLP baseline and as a
cross-check of the C++ path. Many takes are run side by side as one batch.
"""
import numpy as np
import torch

from features import (avatar_row_from_output, input_rows, matrix_to_6d, normalize, quat_to_matrix,
                      scale_feature, scale_output_positions, tip_from_output)
from pairing import WINDOW, posrot_rows, take_rows


def first_avatar_row(user, avatar_target0, avatar_height, touching):
    """The avatar's row for the user's first pose seen against the avatar's target."""
    from features import input_rows, quat_to_matrix
    head_fwd = quat_to_matrix(user.head_quat[:1])[:, :, 2]
    return input_rows(user.head_pos[:1], head_fwd, user.tip[:1], avatar_target0[None],
                      scale_feature(avatar_height, touching))[0]


def posrot_row_from_output(y, target, scale):
    """The avatar's pos-rot row from its own output (6D columns taken as output)."""
    angle = input_rows(y[..., 6:9], normalize(y[..., 0:3]), tip_from_output(y), target, scale)
    return np.concatenate([y[..., 6:9], y[..., 0:6], y[..., 15:18], y[..., 9:15],
                           tip_from_output(y), angle[..., 12:16]], axis=-1)


def input_kind_of(model):
    return 'posrot' if getattr(model, 'n', 12) == 21 else 'angle'


@torch.no_grad()
def retarget(model, users, avatar_targets, avatar_heights):
    """users: takes; avatar_targets: [n_i, 3] avatar-root-frame tracks; returns [n_i, 21] each.

    Pointing outputs come back multiplied by the avatar's scale (spec). A
    pos-rot model (section 5.1.1) gets the scale as input for every take and
    its outputs are used as they come.
    """
    if input_kind_of(model) == 'posrot':
        return _retarget_posrot(model, users, avatar_targets, avatar_heights)
    model.eval()
    k = len(users)
    n = max(u.n_frames for u in users)
    pad = lambda a: np.concatenate([a, np.repeat(a[-1:], n - len(a), axis=0)])
    user_rows = np.stack([pad(take_rows(u)) for u in users])                  # [k, n, 16]
    targets = np.stack([pad(t) for t in avatar_targets])                      # [k, n, 3]
    touching = np.array([u.touching for u in users])
    scales = np.array([h / 1.70 for h in avatar_heights])
    scale_in = np.where(touching, scales, 1.0)
    first = np.stack([first_avatar_row(u, t[0], h, u.touching)
                      for u, t, h in zip(users, targets, avatar_heights)])
    avatar_hist = np.repeat(first[:, None], WINDOW, axis=1)                   # [k, 20, 16]
    outputs = np.zeros((k, n, 21))
    for t in range(n):
        idx = np.clip(np.arange(t - WINDOW + 1, t + 1), 0, None)
        uw = torch.from_numpy(user_rows[:, idx].astype(np.float32))
        aw = torch.from_numpy(avatar_hist.astype(np.float32))
        y = model(uw, aw).double().numpy()
        y = np.where(touching[:, None], y, scale_output_positions(y, scales[:, None]))
        outputs[:, t] = y
        row = avatar_row_from_output(y, targets[:, t], scale_in)
        avatar_hist = np.concatenate([avatar_hist[:, 1:], row[:, None]], axis=1)
    return [outputs[i, :u.n_frames] for i, u in enumerate(users)]


@torch.no_grad()
def _retarget_posrot(model, users, avatar_targets, avatar_heights):
    model.eval()
    k = len(users)
    n = max(u.n_frames for u in users)
    pad = lambda a: np.concatenate([a, np.repeat(a[-1:], n - len(a), axis=0)])
    user_rows = np.stack([pad(posrot_rows(u)) for u in users])
    targets = np.stack([pad(t) for t in avatar_targets])
    scales = np.array([h / 1.70 for h in avatar_heights])
    first = []
    for u, t, s in zip(users, targets, scales):
        # The avatar starts in the user's first pose, scaled about the head to its size.
        h = u.head_pos[0]
        head_rot, hand_rot = quat_to_matrix(u.head_quat[:1]), quat_to_matrix(u.hand_quat[:1])
        su = u.height_m / 1.70
        hand = h + (s / su) * (u.hand_pos[0] - h)
        tip = h + (s / su) * (u.tip[0] - h)
        angle = input_rows(h[None], head_rot[:, :, 2], tip[None], t[:1], s)
        first.append(np.concatenate([h[None], matrix_to_6d(head_rot), hand[None], matrix_to_6d(hand_rot),
                                     tip[None], angle[:, 12:16]], axis=1)[0])
    avatar_hist = np.repeat(np.stack(first)[:, None], WINDOW, axis=1)
    outputs = np.zeros((k, n, 21))
    for t in range(n):
        idx = np.clip(np.arange(t - WINDOW + 1, t + 1), 0, None)
        uw = torch.from_numpy(user_rows[:, idx].astype(np.float32))
        aw = torch.from_numpy(avatar_hist.astype(np.float32))
        y = model(uw, aw).double().numpy()
        outputs[:, t] = y
        row = posrot_row_from_output(y, targets[:, t], scales)
        avatar_hist = np.concatenate([avatar_hist[:, 1:], row[:, None]], axis=1)
    return [outputs[i, :u.n_frames] for i, u in enumerate(users)]
