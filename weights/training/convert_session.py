"""Converts the session CSV of `deixis retarget` (the user's side) into a take.

    convert_session.py SESSION.csv OUT.csv --height 1.70 --mode pointing|touching
        [--user-root x,y,z,yaw_deg] [--person NAME]

World poses (model convention, 30 fps) go into the user's root frame: by
default the first frame's head position and yaw, as `deixis retarget` does.
State labels come from a `state` column when the CSV has one; otherwise they
are estimated from the motion (label_states): Hold where the fingertip is
away from its first-frame (rest) position and nearly still, Begin /
Transition / End for the moving stretches before, between and after the
Holds, Gaze for the head turning just before Begin, Idle for the rest.
Check estimated labels before training on them.
"""
import argparse
import math
import sys

import numpy as np

from features import matrix_to_quat, quat_to_matrix, yaw_matrix
from takes import FPS, STATES, Take, TakeError, write_take

POSE = [f'{j}_{c}' for j in ('head', 'hand') for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')] + \
       ['tip_px', 'tip_py', 'tip_pz', 'user_target_x', 'user_target_y', 'user_target_z']
REQUIRED = ['time'] + POSE
ACTIVE_M = 0.08          # fingertip this far from rest: the arm is engaged
STILL_M_S = 0.10         # slower than this: holding
MIN_HOLD_FRAMES = 5
GAZE_DEG_S = 15.0        # head turning faster than this before Begin: Gaze
MAX_GAZE_FRAMES = 12


def read_session(path):
    def fail(line_no, what):
        raise TakeError(f'{path}:{line_no}: {what}')
    try:
        with open(path, encoding='utf-8') as f:
            lines = f.read().split('\n')
    except (OSError, UnicodeDecodeError) as e:
        raise TakeError(f'{path}: cannot read ({e})') from None
    if lines and lines[-1] == '':
        lines.pop()
    if not lines:
        fail(1, 'empty file')
    header = [c.strip() for c in lines[0].split(',')]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        fail(1, f"missing column(s): {', '.join(missing)}")
    col = {c: i for i, c in enumerate(header)}
    data, states = [], []
    for k, line in enumerate(lines[1:]):
        cells = line.split(',')
        if len(cells) != len(header):
            fail(k + 2, f'expected {len(header)} fields, found {len(cells)}')
        row = []
        for c in REQUIRED:
            try:
                v = float(cells[col[c]])
            except ValueError:
                fail(k + 2, f'{c} {cells[col[c]]!r} is not a number')
            if not math.isfinite(v):
                fail(k + 2, f'{c} is not finite')
            row.append(v)
        data.append(row)
        if 'state' in col:
            s = cells[col['state']].strip()
            if s not in STATES:
                fail(k + 2, f"state {s!r} is not one of {', '.join(STATES)}")
            states.append(STATES.index(s))
    if not data:
        fail(2, 'no frames')
    return np.array(data), (np.array(states) if states else None)


def to_root(data, root):
    """World -> root frame: p_root = Ry(-yaw) (p - origin)."""
    inv = yaw_matrix(-np.radians(root[3]))
    origin = np.asarray(root[:3])
    pos = lambda o: (data[:, o:o + 3] - origin) @ inv.T
    rot = lambda o: matrix_to_quat(inv @ quat_to_matrix(data[:, o:o + 4]))
    c = {name: i for i, name in enumerate(REQUIRED)}
    return (pos(c['head_px']), rot(c['head_qx']), pos(c['hand_px']), rot(c['hand_qx']),
            pos(c['tip_px']), pos(c['user_target_x']))


def default_root(data):
    """First frame's head position and the yaw of its forward axis."""
    f = quat_to_matrix(data[0, 4:8])[:, 2]
    return (data[0, 1], data[0, 2], data[0, 3], math.degrees(math.atan2(f[0], f[2])))


def _runs(mask):
    runs, start = [], None
    for i, m in enumerate(list(mask) + [False]):
        if m and start is None:
            start = i
        elif not m and start is not None:
            runs.append((start, i))
            start = None
    return runs


def label_states(tip, head_quat):
    """Estimated per-frame states (see the module note)."""
    n = len(tip)
    speed = np.zeros(n)
    speed[1:-1] = np.linalg.norm(tip[2:] - tip[:-2], axis=1) * FPS / 2
    speed[0], speed[-1] = speed[1] if n > 1 else 0, speed[-2] if n > 1 else 0
    active = np.linalg.norm(tip - tip[0], axis=1) > ACTIVE_M
    holds = [r for r in _runs(active & (speed < STILL_M_S)) if r[1] - r[0] >= MIN_HOLD_FRAMES]
    state = np.full(n, STATES.index('Idle'))
    if not holds:
        return state
    for a, e in holds:
        state[a:e] = STATES.index('Hold')
    engaged = [r for r in _runs(active) if r[0] <= holds[0][0] < r[1] or r[0] <= holds[-1][0] < r[1]]
    first, last = engaged[0][0], engaged[-1][1]
    state[first:holds[0][0]] = STATES.index('Begin')
    for (_, e0), (a1, _) in zip(holds[:-1], holds[1:]):
        state[e0:a1] = STATES.index('Transition')
    state[holds[-1][1]:last] = STATES.index('End')
    fwd = quat_to_matrix(head_quat)[:, :, 2]
    yaw_rate = np.zeros(n)
    yaw_rate[1:] = np.degrees(np.abs(np.diff(np.arctan2(fwd[:, 0], fwd[:, 2])))) * FPS
    g = first
    while g > 0 and first - g < MAX_GAZE_FRAMES and yaw_rate[g] > GAZE_DEG_S:
        g -= 1
    state[g:first] = STATES.index('Gaze')
    return state


def convert(path, height_m, touching, root=None, person='capture'):
    data, states = read_session(path)
    root = root or default_root(data)
    head, qh, hand, qw, tip, target = to_root(data, root)
    if states is None:
        states = label_states(tip, qh)
    holds = len(_runs(states == STATES.index('Hold')))
    if holds not in (1, 2):
        raise TakeError(f'{path}: found {holds} Hold segments; a take has one or two')
    category = ('touch' if touching else 'point') + ('_one' if holds == 1 else '_two')
    return Take(person=person, height_m=height_m, category=category, state=states, head_pos=head,
                head_quat=qh, hand_pos=hand, hand_quat=qw, tip=tip, target=target,
                extra={'source': path.replace('\n', ' ')})


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('session')
    p.add_argument('out')
    p.add_argument('--height', type=float, default=1.70)
    p.add_argument('--mode', choices=['pointing', 'touching'], required=True)
    p.add_argument('--user-root', help='x,y,z,yaw_deg (default: first frame)')
    p.add_argument('--person', default='capture')
    a = p.parse_args(argv)
    root = tuple(float(v) for v in a.user_root.split(',')) if a.user_root else None
    try:
        take = convert(a.session, a.height, a.mode == 'touching', root, a.person)
    except TakeError as e:
        print(f'error: {e}', file=sys.stderr)
        return 2
    write_take(take, a.out)
    print(f'{a.out}: {take.n_frames} frames, {take.category}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
