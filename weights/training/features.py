"""Input rows and output vectors of the network, vectorised over frames (numpy).

Everything here is in a person's root frame (left-handed, y up, z forward,
x right, metres) and follows shared/docs/model-and-features.md to the letter.
"""
import numpy as np

TRAINING_HEIGHT_M = 1.70
X_AXIS = np.array([1.0, 0.0, 0.0])
Y_AXIS = np.array([0.0, 1.0, 0.0])


def normalize(v):
    """Unit vectors along the last axis; a zero vector stays zero (no NaN)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-12)


def horizontal(v):
    return normalize(v * np.array([1.0, 0.0, 1.0]))


def sagittal(v):
    return normalize(v * np.array([0.0, 1.0, 1.0]))


def signed_angle(a, b, axis):
    """SA(a, b, axis) = acos(clamp(a.b)) * sign(axis . (a x b)), sign(0) = 0."""
    dot = np.clip(np.sum(a * b, axis=-1), -1.0, 1.0)
    return np.arccos(dot) * np.sign(np.sum(np.cross(a, b) * axis, axis=-1))


def unsigned_to(a, axis):
    return np.arccos(np.clip(np.sum(a * axis, axis=-1), -1.0, 1.0))


def quat_to_matrix(q):
    """Quaternions [..., 4] (x, y, z, w) to rotation matrices [..., 3, 3]."""
    q = normalize(q)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - z * w)
    m[..., 0, 2] = 2 * (x * z + y * w)
    m[..., 1, 0] = 2 * (x * y + z * w)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - x * w)
    m[..., 2, 0] = 2 * (x * z - y * w)
    m[..., 2, 1] = 2 * (y * z + x * w)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def matrix_to_quat(m):
    """Rotation matrices [..., 3, 3] to quaternions (x, y, z, w), w >= 0."""
    m = np.asarray(m, dtype=float)
    flat = m.reshape(-1, 3, 3)
    out = np.empty((flat.shape[0], 4))
    for i, r in enumerate(flat):
        tr = r[0, 0] + r[1, 1] + r[2, 2]
        if tr > 0:
            s = np.sqrt(tr + 1.0) * 2
            q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
        elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
            s = np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
            q = [0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
        elif r[1, 1] > r[2, 2]:
            s = np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
            q = [(r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
        else:
            s = np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
            q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s, (r[1, 0] - r[0, 1]) / s]
        q = np.array(q)
        out[i] = q if q[3] >= 0 else -q
    return out.reshape(m.shape[:-2] + (4,))


def matrix_to_6d(m):
    """6D = [forward (third column), up (second column)]."""
    return np.concatenate([m[..., :, 2], m[..., :, 1]], axis=-1)


def matrix_from_6d(v):
    """f = normalize(v[0:3]), u = normalize(v[3:6]), r = u x f; columns (r, u, f).

    Not orthonormalised, as the official code does for the avatar's row.
    """
    f = normalize(v[..., 0:3])
    u = normalize(v[..., 3:6])
    r = np.cross(u, f)
    return np.stack([r, u, f], axis=-1)


def yaw_matrix(yaw_rad):
    """Rotation about +y; yaw 0 faces +z, yaw +90 deg faces +x."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def input_rows(head_pos, head_forward, tip, target, scale):
    """Rows [a0..a11, theta, phi, d, scale] for frames [..., 3] in the root frame.

    scale is what goes in as the 16th number (1 for pointing, height / 1.70
    for touching); see scale_feature().
    """
    t = target - head_pos
    i = tip - head_pos
    f = head_forward
    ht, st = horizontal(t), sagittal(t)
    hi, si = horizontal(i), sagittal(i)
    hf, sf = horizontal(f), sagittal(f)
    neg_y = -Y_AXIS
    a = [
        signed_angle(ht, hf, Y_AXIS), signed_angle(st, sf, X_AXIS),
        signed_angle(ht, hi, Y_AXIS), signed_angle(st, si, X_AXIS),
        signed_angle(hf, hi, Y_AXIS), signed_angle(sf, si, X_AXIS),
        unsigned_to(ht, X_AXIS), unsigned_to(st, neg_y),
        unsigned_to(hi, X_AXIS), unsigned_to(si, neg_y),
        unsigned_to(hf, X_AXIS), unsigned_to(sf, neg_y),
    ]
    # Target feature relative to the root origin (0 in the root frame); phi uses +y.
    theta = unsigned_to(horizontal(target), X_AXIS)
    phi = unsigned_to(sagittal(target), Y_AXIS)
    d = np.minimum(np.linalg.norm(target, axis=-1), 1.0)
    s = np.broadcast_to(np.asarray(scale, dtype=float), theta.shape)
    return np.stack(a + [theta, phi, d, s], axis=-1)


def scale_feature(height_m, touching):
    """Touching: height over the training subject's; pointing: always 1."""
    return height_m / TRAINING_HEIGHT_M if touching else 1.0


def output_vectors(head_rot, head_pos, hand_rot, hand_pos, tip):
    """Ground-truth 21-D outputs: head 6D, head pos, hand 6D, hand pos, tip in hand frame."""
    tip_local = np.einsum('...ji,...j->...i', hand_rot, tip - hand_pos)
    return np.concatenate([matrix_to_6d(head_rot), head_pos,
                           matrix_to_6d(hand_rot), hand_pos, tip_local], axis=-1)


def tip_from_output(y):
    """Fingertip in the root frame = R_hand * y[18:21] + y[15:18], R_hand not orthonormalised."""
    r_hand = matrix_from_6d(y[..., 9:15])
    return np.einsum('...ij,...j->...i', r_hand, y[..., 18:21]) + y[..., 15:18]


def scale_output_positions(y, scale):
    """Pointing: positions (6-8, 15-20) times the scale after the network."""
    y = np.array(y, dtype=float, copy=True)
    y[..., 6:9] *= scale
    y[..., 15:21] *= scale
    return y


def avatar_row_from_output(y, target, scale_in):
    """The autoregressive avatar row computed from the network's own output y."""
    return input_rows(y[..., 6:9], normalize(y[..., 0:3]), tip_from_output(y), target, scale_in)
