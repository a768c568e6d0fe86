"""The take format: one person's deictic motion, 30 fps, in their root frame.

A take file is UTF-8 text:

    # deixis-take 1
    # person: train-170
    # height_m: 1.700
    # category: point_one
    frame,time,state,head_px,...,target_z
    0,0.000000,Idle,...

Header lines start with '# key: value'; `person`, `height_m` and `category`
are required. Columns (all required, in any order): frame, time (s), state
(Idle, Gaze, Begin, Hold, End, Transition), head_px head_py head_pz head_qx
head_qy head_qz head_qw, the same seven for hand_ (right wrist), tip_px tip_py
tip_pz (right index fingertip), target_x target_y target_z. Positions in
metres in the root frame (left-handed, y up, z forward; origin at the eyes in
the upright default posture), quaternions x y z w. Frames are consecutive from
0 at 30 fps.
"""
import math
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

FORMAT_TAG = 'deixis-take 1'
FPS = 30.0
STATES = ('Idle', 'Gaze', 'Begin', 'Hold', 'End', 'Transition')
CATEGORIES = ('point_one', 'point_two', 'touch_one', 'touch_two')
POSE_COLUMNS = (
    [f'head_{c}' for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')]
    + [f'hand_{c}' for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')]
    + ['tip_px', 'tip_py', 'tip_pz', 'target_x', 'target_y', 'target_z'])
COLUMNS = ['frame', 'time', 'state'] + POSE_COLUMNS


class TakeError(ValueError):
    """A take file that cannot be read; the message names file, line and what."""


@dataclass
class Take:
    person: str
    height_m: float
    category: str
    state: np.ndarray        # [n] int index into STATES
    head_pos: np.ndarray     # [n, 3] root frame
    head_quat: np.ndarray    # [n, 4] x y z w
    hand_pos: np.ndarray
    hand_quat: np.ndarray
    tip: np.ndarray
    target: np.ndarray
    extra: dict = field(default_factory=dict)

    @property
    def n_frames(self):
        return len(self.state)

    @property
    def touching(self):
        return self.category.startswith('touch')

    @property
    def two_targets(self):
        return self.category.endswith('two')


def _fmt(x):
    return f'{x:.6f}'


def write_take(take, path):
    """Writes to a temporary name in the same folder, then renames."""
    lines = [f'# {FORMAT_TAG}', f'# person: {take.person}',
             f'# height_m: {take.height_m:.4f}', f'# category: {take.category}']
    for k, v in sorted(take.extra.items()):
        lines.append(f'# {k}: {v}')
    lines.append(','.join(COLUMNS))
    data = np.concatenate([take.head_pos, take.head_quat, take.hand_pos, take.hand_quat,
                           take.tip, take.target], axis=1)
    for i in range(take.n_frames):
        vals = [str(i), _fmt(i / FPS), STATES[int(take.state[i])]] + [_fmt(v) for v in data[i]]
        lines.append(','.join(vals))
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix='.take-', dir=folder)
    try:
        with os.fdopen(fd, 'w', encoding='utf-8') as f:
            f.write('\n'.join(lines) + '\n')
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def read_take(path):
    def fail(line_no, what):
        raise TakeError(f'{path}:{line_no}: {what}')

    try:
        with open(path, encoding='utf-8') as f:
            text = f.read()
    except UnicodeDecodeError as e:
        raise TakeError(f'{path}: not UTF-8 text ({e.reason} at byte {e.start})') from None
    except OSError as e:
        raise TakeError(f'{path}: cannot read ({e.strerror})') from None
    lines = text.split('\n')
    if lines and lines[-1] == '':
        lines.pop()
    if not lines or lines[0].strip() != f'# {FORMAT_TAG}':
        fail(1, f"first line must be '# {FORMAT_TAG}'")
    meta, meta_line = {}, {}
    n = 1
    while n < len(lines) and lines[n].startswith('#'):
        body = lines[n][1:].strip()
        if ':' not in body:
            fail(n + 1, "header line must be '# key: value'")
        k, v = body.split(':', 1)
        meta[k.strip()] = v.strip()
        meta_line[k.strip()] = n + 1
        n += 1
    for key in ('person', 'height_m', 'category'):
        if key not in meta:
            fail(n, f"missing header '# {key}: ...'")
    try:
        height = float(meta['height_m'])
    except ValueError:
        fail(meta_line['height_m'], f"height_m {meta['height_m']!r} is not a number")
    if not (math.isfinite(height) and 0.5 <= height <= 2.5):
        fail(meta_line['height_m'], f'height_m {height} outside 0.5 .. 2.5 m')
    if meta['category'] not in CATEGORIES:
        fail(meta_line['category'], f"category {meta['category']!r} is not one of {', '.join(CATEGORIES)}")
    if n >= len(lines):
        fail(n + 1, 'missing column header row')
    header = [c.strip() for c in lines[n].split(',')]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        fail(n + 1, f"missing column(s): {', '.join(missing)}")
    if len(set(header)) != len(header):
        fail(n + 1, 'duplicate column name')
    index = {c: header.index(c) for c in COLUMNS}
    rows, states = [], []
    for k, line in enumerate(lines[n + 1:]):
        line_no = n + 2 + k
        cells = line.split(',')
        if len(cells) != len(header):
            fail(line_no, f'expected {len(header)} fields, found {len(cells)}')
        try:
            frame = int(cells[index['frame']])
        except ValueError:
            fail(line_no, f"frame {cells[index['frame']]!r} is not an integer")
        if frame != k:
            fail(line_no, f'frame {frame} out of sequence (expected {k})')
        st = cells[index['state']].strip()
        if st not in STATES:
            fail(line_no, f"state {st!r} is not one of {', '.join(STATES)}")
        vals = []
        for c in ['time'] + POSE_COLUMNS:
            cell = cells[index[c]]
            try:
                v = float(cell)
            except ValueError:
                fail(line_no, f'{c} {cell!r} is not a number')
            if not math.isfinite(v):
                fail(line_no, f'{c} is {cell.strip()} (not finite)')
            vals.append(v)
        if abs(vals[0] - frame / FPS) > 0.5 / FPS:
            fail(line_no, f'time {vals[0]} does not match frame {frame} at {FPS:g} fps')
        for q in ('head', 'hand'):
            o = 1 + POSE_COLUMNS.index(f'{q}_qx')
            norm = math.sqrt(sum(x * x for x in vals[o:o + 4]))
            if abs(norm - 1.0) > 1e-3:
                fail(line_no, f'{q} quaternion has norm {norm:.6f}, expected 1')
        states.append(STATES.index(st))
        rows.append(vals[1:])
    if not rows:
        fail(n + 2, 'no frames')
    a = np.array(rows)
    extra = {k: v for k, v in meta.items() if k not in ('person', 'height_m', 'category')}
    return Take(person=meta['person'], height_m=height, category=meta['category'],
                state=np.array(states, dtype=np.int64),
                head_pos=a[:, 0:3], head_quat=a[:, 3:7], hand_pos=a[:, 7:10],
                hand_quat=a[:, 10:14], tip=a[:, 14:17], target=a[:, 17:20], extra=extra)


def state_segments(state):
    """[(state index, first frame, end frame exclusive), ...] runs of equal labels."""
    segs = []
    start = 0
    for i in range(1, len(state) + 1):
        if i == len(state) or state[i] != state[start]:
            segs.append((int(state[start]), start, i))
            start = i
    return segs


def completion_frames(take):
    """t_cs: the first frame of each Hold segment (the user reaches the CS)."""
    hold = STATES.index('Hold')
    return [a for s, a, _ in state_segments(take.state) if s == hold]
