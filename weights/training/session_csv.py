"""Writes a take as the session CSV that `deixis retarget` reads (world coordinates)."""
import numpy as np

from features import matrix_to_quat, quat_to_matrix, yaw_matrix

# Arbitrary rooms, so that the world <-> root transforms are exercised too.
USER_ROOT = (0.5, 1.6, -1.0, 20.0)
AVATAR_ROOT = (-2.0, 0.0, 3.0, -40.0)


def to_world(root, pos, rot=None):
    r = yaw_matrix(np.radians(root[3]))
    p = np.asarray(root[:3]) + pos @ r.T
    return p if rot is None else (p, matrix_to_quat(r @ rot))


def write_session(path, take, avatar_target):
    head, qh = to_world(USER_ROOT, take.head_pos, quat_to_matrix(take.head_quat))
    hand, qw = to_world(USER_ROOT, take.hand_pos, quat_to_matrix(take.hand_quat))
    tip = to_world(USER_ROOT, take.tip)
    user_t = to_world(USER_ROOT, take.target)
    av_t = to_world(AVATAR_ROOT, avatar_target)
    cols = (['frame', 'time'] + [f'head_{c}' for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')]
            + [f'hand_{c}' for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')]
            + ['tip_px', 'tip_py', 'tip_pz', 'user_target_x', 'user_target_y', 'user_target_z',
               'avatar_target_x', 'avatar_target_y', 'avatar_target_z'])
    data = np.concatenate([head, qh, hand, qw, tip, user_t, av_t], axis=1)
    with open(path, 'w') as f:
        f.write(','.join(cols) + '\n')
        for i, row in enumerate(data):
            f.write(f'{i},{i / 30.0:.6f},' + ','.join(f'{v:.7f}' for v in row) + '\n')
