"""Synthetic deictic takes following the paper's capture protocol (section 3.1).

Motion model, from motor-control findings:
- reaches follow the minimum-jerk profile (Flash & Hogan 1985) with a curved
  path (a smooth bump off the straight line) and a primary movement that
  over- or undershoots and is corrected by a short second sub-movement;
- the head starts 100-300 ms before the hand and turns only part of the way
  to the target (the eyes do the rest);
- hand roll, wrist bend, reach and timing are per-person style parameters;
- physiological tremor (8-12 Hz) and tracker noise of about a millimetre.
Completion states are exact before noise: pointing puts the fingertip on the
line from the eyes to the target at a comfortable reach from the shoulder;
touching puts it on the target.
"""
import argparse
import os
import sys
import time
from dataclasses import dataclass, replace

import numpy as np

from body import Body
from features import matrix_to_quat, normalize, yaw_matrix
from takes import FPS, STATES, Take, write_take

TRAIN_HEIGHT_M = 1.70
TEST_HEIGHTS_M = (1.61, 1.72, 1.79)
POINT_AZIMUTHS_DEG = np.arange(-70.0, 70.0 + 1e-9, 17.5)
POINT_HEIGHTS_M = (-0.5, 0.0, 0.5)
POINT_DISTANCE_M = 1.5
TOUCH_AZIMUTHS_DEG = np.arange(-70.0, 70.0 + 1e-9, 35.0)
TOUCH_HEIGHTS_M = (0.0, -0.3, -0.6)
TOUCH_DISTANCES_M = (0.4, 0.5)
TWO_AZIMUTHS_DEG = np.arange(-70.0, 70.0 + 1e-9, 35.0)
TWO_TOUCH_DISTANCE_M = 0.45
TEST_TWO_TARGET_CASES = 8
# Issue 16: the fixed touching distances let a model put the fingertip at a depth
# set by body size and scale alone; --touch-distances draws one per target instead.
# The range is for a 1.70 m person and scales with body size (the arm's reach).
MIN_PAIR_DISTANCE_GAP_M = 0.05


@dataclass(frozen=True)
class Style:
    reach_s: float          # primary reach duration
    head_lead_s: float      # head starts this long before the hand
    head_s: float           # head turn duration
    head_share_yaw: float   # fraction of the target's azimuth the head turns
    head_share_pitch: float
    head_pitch_bias_deg: float
    arc_m: float            # peak deviation of the hand path from the straight line
    arc_dir_deg: float      # 0: bump upward, 90: bump outward (to the right)
    overshoot_m: float      # typical primary-movement endpoint error
    correction_s: float
    hold_s: float
    idle_before_s: float
    idle_after_s: float
    end_s: float
    transition_s: float
    roll_deg: float         # hand roll about the finger axis at the CS
    bend_point_deg: float   # wrist flexion when pointing
    bend_touch_deg: float   # wrist flexion when touching
    reach_frac: float       # pointing: fingertip distance from shoulder / arm length
    tremor_mm: float
    tracker_mm: float


# The training subject was asked to move naturally and neutrally: mid-range values.
TRAINING_STYLE = Style(
    reach_s=0.75, head_lead_s=0.18, head_s=0.55, head_share_yaw=0.70,
    head_share_pitch=0.60, head_pitch_bias_deg=-2.0, arc_m=0.04, arc_dir_deg=30.0,
    overshoot_m=0.015, correction_s=0.20, hold_s=0.9, idle_before_s=0.7,
    idle_after_s=0.6, end_s=0.8, transition_s=0.85, roll_deg=0.0,
    bend_point_deg=5.0, bend_touch_deg=20.0, reach_frac=0.88, tremor_mm=0.5,
    tracker_mm=0.4)


def sample_style(rng):
    """A test person's style: drawn over the whole plausible range."""
    u = rng.uniform
    return Style(
        reach_s=u(0.55, 1.05), head_lead_s=u(0.10, 0.30), head_s=u(0.40, 0.75),
        head_share_yaw=u(0.50, 0.90), head_share_pitch=u(0.40, 0.85),
        head_pitch_bias_deg=u(-6.0, 3.0), arc_m=u(0.015, 0.08), arc_dir_deg=u(-20.0, 80.0),
        overshoot_m=u(0.005, 0.03), correction_s=u(0.15, 0.28), hold_s=u(0.5, 1.5),
        idle_before_s=u(0.4, 1.1), idle_after_s=u(0.4, 0.9), end_s=u(0.6, 1.1),
        transition_s=u(0.6, 1.2), roll_deg=u(-35.0, 35.0), bend_point_deg=u(-8.0, 18.0),
        bend_touch_deg=u(5.0, 35.0), reach_frac=u(0.78, 0.96), tremor_mm=u(0.3, 0.9),
        tracker_mm=u(0.3, 0.6))


def jitter(style, rng):
    """Take-to-take variation of one person around their style."""
    t = lambda v: v * rng.uniform(0.88, 1.12)
    return replace(
        style, reach_s=t(style.reach_s), head_lead_s=float(np.clip(t(style.head_lead_s), 0.1, 0.3)),
        head_s=t(style.head_s), head_share_yaw=float(np.clip(style.head_share_yaw + rng.normal(0, 0.04), 0.3, 1.0)),
        head_share_pitch=float(np.clip(style.head_share_pitch + rng.normal(0, 0.04), 0.2, 1.0)),
        arc_m=t(style.arc_m), arc_dir_deg=style.arc_dir_deg + rng.normal(0, 10.0),
        overshoot_m=style.overshoot_m * rng.uniform(0.3, 1.3) * rng.choice([-1.0, 1.0]),
        correction_s=t(style.correction_s), hold_s=t(style.hold_s),
        idle_before_s=t(style.idle_before_s), idle_after_s=t(style.idle_after_s),
        end_s=t(style.end_s), transition_s=t(style.transition_s),
        roll_deg=style.roll_deg + rng.normal(0, 4.0), reach_frac=float(np.clip(
            style.reach_frac + rng.normal(0, 0.015), 0.7, 0.98)))


def min_jerk(tau):
    """Flash-Hogan position profile 10t^3 - 15t^4 + 6t^5 on [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)


def linear(tau):
    return np.clip(tau, 0.0, 1.0)


def arc_bump(tau):
    """Path curvature: 64 t^3 (1-t)^3 peaks at 1 mid-way, flat to 2nd order at the ends."""
    tau = np.clip(tau, 0.0, 1.0)
    return 64.0 * tau ** 3 * (1 - tau) ** 3


class Piecewise:
    """A value that rests between minimum-jerk segments (t0, t1, p0, p1, arc)."""

    def __init__(self, initial):
        self.initial = np.asarray(initial, dtype=float)
        self.segments = []

    def move(self, t0, t1, p1, arc=None, profile=min_jerk):
        p0 = self.segments[-1][3] if self.segments else self.initial
        self.segments.append((t0, t1, p0, np.asarray(p1, dtype=float),
                              None if arc is None else np.asarray(arc, dtype=float), profile))

    @property
    def final(self):
        return self.segments[-1][3] if self.segments else self.initial

    def __call__(self, t):
        out = np.broadcast_to(self.initial, t.shape + self.initial.shape).copy()
        for t0, t1, p0, p1, arc, profile in self.segments:
            tau = (t - t0) / (t1 - t0)
            active = t >= t0
            s = profile(tau)[..., None] if self.initial.ndim else profile(tau)
            value = p0 + (p1 - p0) * s
            if arc is not None:
                value = value + arc * arc_bump(tau)[..., None]
            mask = active[..., None] if self.initial.ndim else active
            out = np.where(mask, value, out)
        return out


def head_rotation(yaw, elev):
    """R = Ry(yaw) Rx(-elev): yaw to the right, elevation up positive."""
    c, s = np.cos(-elev), np.sin(-elev)
    rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    return yaw_matrix(yaw) @ rx


def target_angles(target):
    return np.array([np.arctan2(target[0], target[2]),
                     np.arctan2(target[1], np.hypot(target[0], target[2]))])


def pointing_tip(head, target, shoulder, reach):
    """Point on the eye-target ray at distance `reach` from the shoulder (the CS)."""
    d = normalize(target - head)
    w = head - shoulder
    b = d @ w
    lam = -b + np.sqrt(b * b - (w @ w - reach * reach))
    return head + lam * d


def arc_vector(p0, p1, style, side_sign=1.0):
    """Offset perpendicular to the movement: upward and outward mix per style."""
    move = normalize(p1 - p0)
    a = np.radians(style.arc_dir_deg)
    want = np.array([side_sign * np.sin(a), np.cos(a), 0.0])
    perp = want - (want @ move) * move
    return style.arc_m * normalize(perp)


def hand_rotations(tip, shoulder, activation, style, touching):
    """Wrist frames (columns r, u, f) in the official checkpoints' hand convention
    (Unity's right hand): r along the fingers (shoulder->tip, bent and rolled),
    u out of the back of the hand, f = r x u towards the thumb."""
    f = normalize(tip - shoulder)  # the finger axis, built as a forward axis below
    # Reference up: back of the hand forward at rest (arm down), up when pointing ahead.
    ref = normalize(np.stack([np.zeros(len(f)), 1.0 + f[:, 1], -f[:, 1]], axis=1))
    u = normalize(ref - np.sum(ref * f, axis=1, keepdims=True) * f)
    bend = np.radians(style.bend_touch_deg if touching else style.bend_point_deg) * activation
    f, u = (f * np.cos(bend)[:, None] - u * np.sin(bend)[:, None],
            u * np.cos(bend)[:, None] + f * np.sin(bend)[:, None])
    roll = np.radians(style.roll_deg) * activation
    side = np.cross(u, f)
    u = u * np.cos(roll)[:, None] + side * np.sin(roll)[:, None]
    # The finger axis becomes the frame's right axis; forward = right x up.
    return np.stack([f, u, -np.cross(u, f)], axis=-1)


def small_rotations(n, sigma_rad, rng):
    """Random rotations of about sigma_rad (Rodrigues), for tracker orientation noise."""
    w = rng.normal(0.0, sigma_rad, size=(n, 3))
    angle = np.linalg.norm(w, axis=1)
    k = normalize(w)
    kx = np.zeros((n, 3, 3))
    kx[:, 0, 1], kx[:, 0, 2], kx[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    kx[:, 1, 0], kx[:, 2, 0], kx[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    eye = np.broadcast_to(np.eye(3), (n, 3, 3))
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return eye + s * kx + (1 - c) * kx @ kx


def generate_take(body, style, category, targets, rng, person='person', noise=True):
    """One take: targets is one (single) or two (sequence) root-frame positions."""
    touching = category.startswith('touch')
    two = category.endswith('two')
    assert len(targets) == (2 if two else 1)
    st = jitter(style, rng)
    shoulder = body.right_shoulder
    rest_tip = body.rest_tip
    tip = Piecewise(rest_tip)
    head = Piecewise(np.zeros(2))
    act = Piecewise(np.array(0.0))
    target_track = Piecewise(targets[0])
    labels = []                           # (state, start time)

    def reach_to(t_head, target, from_tip, transition):
        """Head turn from t_head, hand reach after the lead; returns CS time."""
        angles = target_angles(target)
        goal = np.array([st.head_share_yaw * angles[0],
                         st.head_share_pitch * angles[1] + np.radians(st.head_pitch_bias_deg)])
        t_hand = t_head + st.head_lead_s
        reach_s = st.transition_s if transition else st.reach_s
        head.move(t_head, t_head + min(st.head_s, st.head_lead_s + reach_s), goal)
        head_final = body.neck_pivot + head_rotation(*goal) @ body.eye_offset
        if touching:
            cs = np.asarray(target, dtype=float)
        else:
            cs = pointing_tip(head_final, np.asarray(target, float), shoulder,
                              st.reach_frac * body.arm_length)
        direction = normalize(cs - from_tip)
        lateral = normalize(np.cross(direction, np.array([0.0, 1.0, 0.0])))
        miss = st.overshoot_m * direction + rng.normal(0.0, abs(st.overshoot_m) * 0.4) * lateral
        t_primary = t_hand + reach_s
        tip.move(t_hand, t_primary, cs + miss, arc_vector(from_tip, cs, st))
        t_cs = t_primary + st.correction_s
        tip.move(t_primary, t_cs, cs)
        if not transition:
            act.move(t_hand, t_primary, np.array(1.0))
        return t_hand, t_cs, cs

    t = st.idle_before_s
    labels.append(('Idle', 0.0))
    labels.append(('Gaze', t))
    t_hand, t_cs, cs = reach_to(t, targets[0], rest_tip, False)
    labels.append(('Begin', t_hand))
    labels.append(('Hold', t_cs))
    t = t_cs + st.hold_s
    if two:
        labels.append(('Transition', t))
        t_hand2 = t + st.head_lead_s
        # The paper moves the target linearly during a transition.
        target_track.move(t, t_hand2 + st.transition_s, targets[1], profile=linear)
        _, t_cs, cs = reach_to(t, targets[1], cs, True)
        labels.append(('Hold', t_cs))
        t = t_cs + st.hold_s * rng.uniform(0.8, 1.2)
    labels.append(('End', t))
    t_hand_back = t + st.end_s
    tip.move(t, t_hand_back, rest_tip, arc_vector(cs, rest_tip, st) * 0.5)
    act.move(t, t_hand_back, np.array(0.0))
    t_head0 = t + rng.uniform(0.0, 0.1)
    head.move(t_head0, t_head0 + st.head_s, np.zeros(2))
    t_done = max(t_hand_back, t_head0 + st.head_s)
    labels.append(('Idle', t_done))
    total = t_done + st.idle_after_s

    n = int(np.floor(total * FPS)) + 1
    times = np.arange(n) / FPS
    state = np.zeros(n, dtype=np.int64)
    for name, start in labels:
        state[times >= start - 1e-9] = STATES.index(name)
    tip_pos = tip(times)
    angles = head(times)
    head_rot = np.stack([head_rotation(y, e) for y, e in angles])
    head_pos = body.neck_pivot + head_rot @ body.eye_offset
    activation = act(times)
    hand_rot = hand_rotations(tip_pos, shoulder, activation, st, touching)
    hand_pos = tip_pos - hand_rot @ body.tip_in_hand
    target = target_track(times)

    if noise:
        # Tremor moves the whole hand; tracker noise is independent per sensor.
        tremor = np.zeros((n, 3))
        for axis in range(3):
            hz, phase = rng.uniform(8.0, 12.0), rng.uniform(0, 2 * np.pi)
            tremor[:, axis] = st.tremor_mm * 1e-3 * np.sin(2 * np.pi * hz * times + phase) / np.sqrt(3)
        sigma = st.tracker_mm * 1e-3 / np.sqrt(3)
        tip_pos = tip_pos + tremor + rng.normal(0, sigma, (n, 3))
        hand_pos = hand_pos + tremor + rng.normal(0, sigma, (n, 3))
        head_pos = head_pos + rng.normal(0, sigma * 0.5, (n, 3))
        head_rot = small_rotations(n, np.radians(0.1), rng) @ head_rot
        hand_rot = small_rotations(n, np.radians(0.2), rng) @ hand_rot

    return Take(person=person, height_m=body.height_m, category=category, state=state,
                head_pos=head_pos, head_quat=matrix_to_quat(head_rot), hand_pos=hand_pos,
                hand_quat=matrix_to_quat(hand_rot), tip=tip_pos, target=target,
                extra={'generator': 'deixis synthetic 1',
                       'targets': ' '.join(f'{v:.4f}' for p in targets for v in p)})


def cylinder_point(azimuth_deg, height_m, distance_m):
    a = np.radians(azimuth_deg)
    return np.array([distance_m * np.sin(a), height_m, distance_m * np.cos(a)])


def single_targets(touching):
    if touching:
        return [cylinder_point(a, h, d) for d in TOUCH_DISTANCES_M for h in TOUCH_HEIGHTS_M
                for a in TOUCH_AZIMUTHS_DEG]
    return [cylinder_point(a, h, POINT_DISTANCE_M) for h in POINT_HEIGHTS_M for a in POINT_AZIMUTHS_DEG]


def two_target_grid(touching):
    heights = TOUCH_HEIGHTS_M if touching else POINT_HEIGHTS_M
    d = TWO_TOUCH_DISTANCE_M if touching else POINT_DISTANCE_M
    return [cylinder_point(a, h, d) for h in heights for a in TWO_AZIMUTHS_DEG]


CATEGORY_IDS = {'point_one': 0, 'point_two': 1, 'touch_one': 2, 'touch_two': 3}


def drawn_touch_distances(rng, n, touch_range, body_scale, min_gap=None):
    """n touching distances drawn uniformly from touch_range (metres at 1.70 m)
    times body_scale; with min_gap the n differ pairwise by at least min_gap x body_scale."""
    lo, hi = (v * body_scale for v in touch_range)
    while True:
        d = rng.uniform(lo, hi, n)
        if min_gap is None or n < 2 or np.min(np.abs(np.diff(np.sort(d)))) >= min_gap * body_scale:
            return d


def with_distance(point, distance_m):
    """The point moved along its horizontal direction from the root to distance_m."""
    return np.array([point[0], point[1], point[2]]) * np.array([1.0, 0.0, 1.0]) \
        * (distance_m / np.hypot(point[0], point[2])) + np.array([0.0, point[1], 0.0])


def person_takes(person, height, style, seed, repeats_single, two_cases=None, touch_range=None,
                 touch_scaled=True):
    """All takes of one person; two_cases None means every ordered pair of the grid.

    touch_range (lo, hi), metres at 1.70 m: every touching target gets a distance
    drawn per take (its own random stream, so the motions' draws stay as without
    it), scaled with the body size; the two targets of a pair differ by at least
    MIN_PAIR_DISTANCE_GAP_M (scaled). None keeps the fixed grids (the test people's).
    touch_scaled False: the range and the gap in metres for every body size, as
    the fixed grids are (targets placed in the world, whoever touches them).
    """
    body = Body(height)
    pid = int(round(height * 100))
    out = []
    for category, cid in CATEGORY_IDS.items():
        touching = category.startswith('touch')
        if category.endswith('one'):
            grid = single_targets(touching)
            if touching and touch_range is not None:
                # Every (azimuth, height) once per fixed distance, as many takes as before.
                grid = [t for t in grid if abs(np.hypot(t[0], t[2]) - TOUCH_DISTANCES_M[0]) < 1e-9] \
                    * len(TOUCH_DISTANCES_M)
            jobs = [[t] for _ in range(repeats_single) for t in grid]
        else:
            grid = two_target_grid(touching)
            pairs = [(i, j) for i in range(len(grid)) for j in range(len(grid)) if i != j]
            if two_cases is not None:
                pick = np.random.default_rng([seed, pid, cid, 999]).permutation(len(pairs))[:two_cases]
                pairs = [pairs[k] for k in sorted(pick)]
            jobs = [[grid[i], grid[j]] for i, j in pairs]
        for k, targets in enumerate(jobs):
            if touching and touch_range is not None:
                d = drawn_touch_distances(np.random.default_rng([seed, pid, cid, k, 4242]), len(targets),
                                          touch_range, body.s if touch_scaled else 1.0,
                                          MIN_PAIR_DISTANCE_GAP_M)
                targets = [with_distance(t, di) for t, di in zip(targets, d)]
            rng = np.random.default_rng([seed, pid, cid, k])
            out.append((f'{person}-{category}-{k:03d}',
                        generate_take(body, style, category, targets, rng, person=person)))
    return out


def test_people(seed, extra_heights=()):
    """The test people: styles drawn in order, the default three first, so adding
    heights leaves the 161/172/179 cm people exactly as they were."""
    rng = np.random.default_rng([seed, 7777])
    heights = list(TEST_HEIGHTS_M) + [h for h in extra_heights if h not in TEST_HEIGHTS_M]
    return [(f'test-{int(round(h * 100))}', h, sample_style(rng)) for h in heights]


def heights_arg(text):
    try:
        out = [float(v) for v in text.split(',') if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: expected heights in metres, comma-separated') from None
    for h in out:
        if not 1.0 <= h <= 2.3:
            raise argparse.ArgumentTypeError(f'height {h} m outside 1.0 .. 2.3 m')
    return out


def distance_range_arg(text):
    try:
        lo, hi = (float(v) for v in text.split(','))
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r}: expected LO,HI in metres') from None
    if not 0.15 <= lo < hi <= 1.0 or hi - lo < 2 * MIN_PAIR_DISTANCE_GAP_M:
        raise argparse.ArgumentTypeError(f'{text!r}: need 0.15 <= LO < HI <= 1.0 m, HI - LO >= '
                                         f'{2 * MIN_PAIR_DISTANCE_GAP_M} m')
    return lo, hi


def main(argv=None):
    p = argparse.ArgumentParser(description='Generate synthetic deictic takes (train and test people).')
    p.add_argument('--out', default=os.path.join(os.path.dirname(__file__), '..', '..', 'out', 'takes'))
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--repeats', type=int, default=2, help='takes per single-target grid point (training person)')
    p.add_argument('--two-cases', type=int, default=None,
                   help='two-target takes per category of the 170 cm person (default: every ordered pair)')
    p.add_argument('--train-heights', type=heights_arg, default=[],
                   help='further training people (the training style, other body sizes), e.g. 1.40,1.50,1.60')
    p.add_argument('--extra-repeats', type=int, default=1, help='single-target repeats of those people')
    p.add_argument('--extra-two-cases', type=int, default=40, help='two-target takes per category of those people')
    p.add_argument('--test-heights', type=heights_arg, default=[],
                   help='test people beyond 161/172/179 cm (styles drawn after theirs), e.g. 1.45,1.95')
    p.add_argument('--no-test', action='store_true', help='training people only (validation sets)')
    p.add_argument('--touch-distances', type=distance_range_arg, default=None,
                   help='LO,HI metres (at 1.70 m, scaled with body size): touching targets of the training '
                        'people at distances drawn per take (issue 16); default: the fixed 0.40/0.50 and 0.45 m '
                        'grids. The test people always keep the fixed grids.')
    p.add_argument('--touch-distances-unscaled', action='store_true',
                   help='--touch-distances in metres for every body size (not scaled with it)')
    a = p.parse_args(argv)
    start = time.time()
    people = [('train-170', TRAIN_HEIGHT_M, TRAINING_STYLE, 'train', a.repeats, a.two_cases)]
    people += [(f'train-{int(round(h * 100))}', h, TRAINING_STYLE, 'train', a.extra_repeats, a.extra_two_cases)
               for h in a.train_heights if abs(h - TRAIN_HEIGHT_M) > 1e-9]
    if not a.no_test:
        people += [(name, h, s, 'test', 1, TEST_TWO_TARGET_CASES)
                   for name, h, s in test_people(a.seed, a.test_heights)]
    total = 0
    for name, h, style, split, reps, two in people:
        folder = os.path.join(a.out, split, name)
        os.makedirs(folder, exist_ok=True)
        takes = person_takes(name, h, style, a.seed, reps, two,
                             a.touch_distances if split == 'train' else None,
                             not a.touch_distances_unscaled)
        for i, (take_name, take) in enumerate(takes):
            write_take(take, os.path.join(folder, take_name + '.csv'))
            if i % 50 == 0 or i == len(takes) - 1:
                print(f'\r{name}: {i + 1}/{len(takes)} takes ({time.time() - start:.0f} s)', end='', flush=True)
        print()
        total += len(takes)
    print(f'wrote {total} takes to {os.path.abspath(a.out)} in {time.time() - start:.1f} s')


if __name__ == '__main__':
    sys.exit(main())
