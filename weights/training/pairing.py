"""Motion pairing (section 3.2), scale augmentation (3.3) and training clips.

Two takes of the same category are time-warped state by state so that their
states line up: each state lasts as long as the longer of the two, and each
take's time is mapped onto the common timeline by a monotone piecewise cubic
(Fritsch-Butland, scipy's PchipInterpolator) through the state boundaries.
"""
import numpy as np
from scipy.interpolate import PchipInterpolator

from features import input_rows, matrix_to_6d, output_vectors, quat_to_matrix, scale_feature
from takes import STATES, Take, state_segments

CLIP_LENGTH = 30
CLIP_OVERLAP = 10
WINDOW = 20
TOUCH_SCALES = (0.9, 1.0, 1.1)


class PairingError(ValueError):
    pass


def common_timeline(seg_a, seg_b):
    """State lengths of the paired timeline: the longer of each pair of states."""
    if [s for s, _, _ in seg_a] != [s for s, _, _ in seg_b]:
        names = lambda segs: '-'.join(STATES[s] for s, _, _ in segs)
        raise PairingError(f'state sequences differ: {names(seg_a)} vs {names(seg_b)}')
    return [max(ea - sa, eb - sb) for (_, sa, ea), (_, sb, eb) in zip(seg_a, seg_b)]


def warp_function(segments, lengths):
    """Source frame time as a monotone cubic of the common frame index.

    Knots: the start of each common state maps to the start of the source
    state; the last common frame maps to the last source frame.
    """
    out_knots = np.concatenate([[0], np.cumsum(lengths)[:-1], [sum(lengths) - 1]]).astype(float)
    src_knots = np.array([s for _, s, _ in segments] + [segments[-1][2] - 1], dtype=float)
    if len(out_knots) > 2 and out_knots[-1] == out_knots[-2]:
        out_knots, src_knots = out_knots[:-1], src_knots[:-1]
    return PchipInterpolator(out_knots, src_knots)


def _lerp(a, idx):
    i0 = np.clip(np.floor(idx).astype(int), 0, len(a) - 1)
    i1 = np.minimum(i0 + 1, len(a) - 1)
    w = (idx - i0)[:, None]
    return a[i0] * (1 - w) + a[i1] * w


def _nlerp_quat(q, idx):
    i0 = np.clip(np.floor(idx).astype(int), 0, len(q) - 1)
    i1 = np.minimum(i0 + 1, len(q) - 1)
    w = (idx - i0)[:, None]
    q1 = q[i1] * np.sign(np.sum(q[i0] * q[i1], axis=1, keepdims=True) + 1e-12)
    out = q[i0] * (1 - w) + q1 * w
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def resample(take, src_times, state):
    return Take(person=take.person, height_m=take.height_m, category=take.category,
                state=state, head_pos=_lerp(take.head_pos, src_times),
                head_quat=_nlerp_quat(take.head_quat, src_times),
                hand_pos=_lerp(take.hand_pos, src_times),
                hand_quat=_nlerp_quat(take.hand_quat, src_times),
                tip=_lerp(take.tip, src_times), target=_lerp(take.target, src_times),
                extra=dict(take.extra))


def pair_takes(a, b):
    """Both takes warped onto one timeline whose states line up frame by frame."""
    if a.category != b.category:
        raise PairingError(f'categories differ: {a.category} vs {b.category}')
    seg_a, seg_b = state_segments(a.state), state_segments(b.state)
    lengths = common_timeline(seg_a, seg_b)
    state = np.concatenate([np.full(n, s) for (s, _, _), n in zip(seg_a, lengths)])
    frames = np.arange(sum(lengths), dtype=float)
    out = []
    for take, segs in ((a, seg_a), (b, seg_b)):
        src = np.clip(warp_function(segs, lengths)(frames), 0.0, take.n_frames - 1)
        out.append(resample(take, src, state))
    return out[0], out[1]


def scaled(take, s):
    """Section 3.3: hand, fingertip and target scaled about the head joint."""
    if s == 1.0:
        return take
    h = take.head_pos
    return Take(person=take.person, height_m=take.height_m * s, category=take.category,
                state=take.state, head_pos=h, head_quat=take.head_quat,
                hand_pos=h + s * (take.hand_pos - h), hand_quat=take.hand_quat,
                tip=h + s * (take.tip - h), target=h + s * (take.target - h), extra=take.extra)


def take_rows(take):
    """Network input rows [n, 16] of a take (scale handled per pointing/touching)."""
    head_rot = quat_to_matrix(take.head_quat)
    return input_rows(take.head_pos, head_rot[:, :, 2], take.tip, take.target,
                      scale_feature(take.height_m, take.touching))


def posrot_rows(take):
    """Section 5.1.1's pos-rot rows [n, 25]: head position and 6D, hand position and 6D,
    fingertip, target feature, and the scale height / 1.70 for pointing and touching alike."""
    head_rot, hand_rot = quat_to_matrix(take.head_quat), quat_to_matrix(take.hand_quat)
    angle = input_rows(take.head_pos, head_rot[:, :, 2], take.tip, take.target, take.height_m / 1.70)
    return np.concatenate([take.head_pos, matrix_to_6d(head_rot), take.hand_pos,
                           matrix_to_6d(hand_rot), take.tip, angle[:, 12:16]], axis=1)


def rows_for(take, input_kind):
    return posrot_rows(take) if input_kind == 'posrot' else take_rows(take)


def take_outputs(take, input_kind='angle'):
    """Ground-truth outputs [n, 21]; with angle input, pointing outputs are for scale 1
    (divided back); pos-rot outputs are the avatar's own (its scale is an input)."""
    y = output_vectors(quat_to_matrix(take.head_quat), take.head_pos,
                       quat_to_matrix(take.hand_quat), take.hand_pos, take.tip)
    if not take.touching and input_kind == 'angle':
        s = take.height_m / 1.70
        y[:, 6:9] /= s
        y[:, 15:21] /= s
    return y


def clip_starts(n_frames, length=CLIP_LENGTH):
    step = length - CLIP_OVERLAP
    return list(range(0, n_frames - length + 1, step))


def pair_clips(user, avatar, input_kind='angle', with_targets=False, length=CLIP_LENGTH):
    """Clips of (user rows, avatar rows, avatar outputs), each [k, 30, *].

    with_targets: also the avatar's target track [k, 30, 3] (root frame) and the
    factor [k] that turns its outputs into its own positions (height / 1.70 for
    pointing with the angle input, whose outputs are for scale 1; else 1), which
    a closed-loop loss needs to compute the avatar's rows from its outputs.
    """
    u, a = pair_takes(user, avatar)
    ru, ra, ya = rows_for(u, input_kind), rows_for(a, input_kind), take_outputs(a, input_kind)
    starts = clip_starts(len(ru), length)
    pos_scale = a.height_m / 1.70 if (not a.touching and input_kind == 'angle') else 1.0
    if not starts:
        w = ru.shape[1]
        out = (np.zeros((0, length, w)), np.zeros((0, length, w)), np.zeros((0, length, 21)))
        return out + (np.zeros((0, length, 3)), np.zeros(0)) if with_targets else out
    idx = np.array(starts)[:, None] + np.arange(length)
    if with_targets:
        return ru[idx], ra[idx], ya[idx], a.target[idx], np.full(len(starts), pos_scale)
    return ru[idx], ra[idx], ya[idx]


def sample_pairs(takes, rng, n_pairs, touch_share=None):
    """Random ordered pairs of takes of the same category with different targets.

    Categories are equally likely; touch_share (0..1) instead draws a touching
    category with that probability (issue 16: more touching clips), then one of
    its kind uniformly.
    """
    by_cat = {}
    for i, t in enumerate(takes):
        by_cat.setdefault(t.category, []).append(i)
    cats = sorted(by_cat)
    touch = [c for c in cats if c.startswith('touch')]
    point = [c for c in cats if not c.startswith('touch')]
    pairs = []
    while len(pairs) < n_pairs:
        if touch_share is None or not touch or not point:
            members = by_cat[cats[rng.integers(len(cats))]]
        else:
            kind = touch if rng.random() < touch_share else point
            members = by_cat[kind[rng.integers(len(kind))]]
        i, j = rng.choice(members, size=2, replace=False)
        if takes[i].extra.get('targets') == takes[j].extra.get('targets'):
            continue
        pairs.append((int(i), int(j)))
    return pairs


def build_clips(takes, pairs, rng, input_kind='angle', with_targets=False, length=CLIP_LENGTH,
                touch_scales=True):
    """Clips for the given pairs; touching takes (with pos-rot input, all takes: section
    5.1.1) get a random scale in {0.9, 1, 1.1} each, user and avatar independently.

    with_targets adds the avatar's target tracks and output scales (pair_clips);
    the random draws, and so the clips, are the same either way. length: frames per
    clip (30, the paper's; longer clips give closed-loop training longer rollouts).
    touch_scales False: no scaling of touching takes (issue 16: scaling the target's
    distance with the scale input teaches a depth set by the scale; with several
    body sizes in the data the sizes are there without it). Pos-rot takes keep it.
    """
    parts = []
    for i, j in pairs:
        a, b = takes[i], takes[j]
        if input_kind == 'posrot' or (a.touching and touch_scales):
            a = scaled(a, TOUCH_SCALES[rng.integers(3)])
            b = scaled(b, TOUCH_SCALES[rng.integers(3)])
        parts.append(pair_clips(a, b, input_kind, with_targets, length))
    return tuple(np.concatenate([p[k] for p in parts]).astype(np.float32) for k in range(len(parts[0])))
