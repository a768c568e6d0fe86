"""Autoregressive retargeting in PyTorch, as the engine does it (spec section
"Windows and the autoregressive avatar"); used for the MLP baseline and as a
cross-check of the C++ path. Many takes are run side by side as one batch.
"""
import numpy as np
import torch

from features import avatar_row_from_output, scale_feature, scale_output_positions
from pairing import WINDOW, take_rows


def first_avatar_row(user, avatar_target0, avatar_height, touching):
    """The avatar's row for the user's first pose seen against the avatar's target."""
    from features import input_rows, quat_to_matrix
    head_fwd = quat_to_matrix(user.head_quat[:1])[:, :, 2]
    return input_rows(user.head_pos[:1], head_fwd, user.tip[:1], avatar_target0[None],
                      scale_feature(avatar_height, touching))[0]


@torch.no_grad()
def retarget(model, users, avatar_targets, avatar_heights):
    """users: takes; avatar_targets: [n_i, 3] avatar-root-frame tracks; returns [n_i, 21] each.

    Pointing outputs come back multiplied by the avatar's scale (spec).
    """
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
