"""Generated sessions for measuring target inference (scene/README.md, "Proof").

Each session: one person (the training generator's test people and more
people drawn the same way, weights/training/generator.py) in a room of 3 to 8
candidate objects, of which some pairs are 6 to 10 degrees apart as seen from
the user's eyes; they point at or touch the objects one after another with
the generator's takes (one or two targets each), and stand idle between
takes, looking around with the hand down. The avatar's room is another room
with the same objects elsewhere (most matched by id, some by label only).

Writes, per session, the session CSV in the user's room (the columns of
`deixis retarget`, with the true targets, plus truth columns: state, take,
true_object, true_action) and the two room files; and manifest.json.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', '..', 'weights', 'training'))

from body import Body  # noqa: E402
from features import matrix_to_quat, normalize, quat_to_matrix, yaw_matrix  # noqa: E402
from generator import TEST_HEIGHTS_M, generate_take, head_rotation, min_jerk, sample_style, small_rotations  # noqa: E402
from takes import FPS, STATES  # noqa: E402

MIN_SEPARATION_DEG = 6.0     # no two objects closer than this, seen from the eyes
CLOSE_PAIR_DEG = (6.0, 10.0)  # the close pairs


def angle_deg(a, b):
    return math.degrees(math.acos(float(np.clip(normalize(a) @ normalize(b), -1.0, 1.0))))


def direction(az_deg, el_deg):
    a, e = math.radians(az_deg), math.radians(el_deg)
    return np.array([math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)])


def touch_point(rng, s):
    """A touchable object within reach, in the root frame (eyes at the origin)."""
    az = rng.uniform(-60.0, 60.0)
    h = rng.uniform(-0.6, -0.05) * s
    d = rng.uniform(0.38, 0.5) * s
    a = math.radians(az)
    return np.array([d * math.sin(a), h, d * math.cos(a)])


def point_point(rng):
    az, el = rng.uniform(-70.0, 70.0), rng.uniform(-22.0, 20.0)
    return direction(az, el) * rng.uniform(1.3, 3.2)


def near(p, rng, s, touch):
    """A neighbour 6..10 degrees from p (seen from the eyes), at a similar distance."""
    sep = rng.uniform(*CLOSE_PAIR_DEG)
    turn = rng.uniform(0, 2 * math.pi)
    d = normalize(p)
    side = normalize(np.cross(d, [0.0, 1.0, 0.0]))
    up = np.cross(side, d)
    axis = math.cos(turn) * side + math.sin(turn) * up
    q = math.cos(math.radians(sep)) * d + math.sin(math.radians(sep)) * axis
    dist = np.linalg.norm(p) * (rng.uniform(0.95, 1.05) if touch else rng.uniform(0.85, 1.2))
    return q * dist


def layout(rng, n, s, n_close, n_touch=None):
    """n object positions in the root frame with n_close close pairs; (positions, touchable flags)."""
    if n_touch is None:
        n_touch = int(rng.integers(1, max(2, n // 2) + 1))
    for _ in range(1000):
        pts, touch = [], []
        close_left = n_close
        while len(pts) < n:
            t = len([x for x in touch if x]) < n_touch
            if close_left > 0 and len(pts) > 0 and rng.uniform() < 0.6:
                k = int(rng.integers(0, len(pts)))
                if touch[k] and not t:
                    continue
                p = near(pts[k], rng, s, touch[k])
                t = touch[k]
                close_left -= 1
            else:
                p = touch_point(rng, s) if t else point_point(rng)
            pts.append(p)
            touch.append(t)
        seps = [angle_deg(a, b) for i, a in enumerate(pts) for b in pts[i + 1:]]
        ok = min(seps) >= MIN_SEPARATION_DEG and sum(touch) == n_touch
        ok = ok and all(abs(p[0]) < 5 for p in pts)
        # Touch targets must be reachable and not buried in the body.
        ok = ok and all(np.linalg.norm(p) < 0.55 * s or not t for p, t in zip(pts, touch))
        if ok and sum(1 for x in seps if x <= CLOSE_PAIR_DEG[1]) >= 1:
            return pts, touch
    raise RuntimeError('no layout found')


LABELS = ['tv', 'lamp', 'plant', 'clock', 'poster', 'window', 'shelf', 'speaker', 'vase', 'mug',
          'button', 'book', 'phone', 'remote', 'cup', 'switch']


def room_json(name, root, objs):
    """objs: list of (id, label, position_root, size, touchable)."""
    r = yaw_matrix(math.radians(root[3]))
    out = []
    for oid, label, p, size, touchable in objs:
        pw = np.asarray(root[:3]) + r @ p
        yaw = root[3] + float(np.degrees(math.atan2(p[0], p[2])))
        out.append({'id': oid, 'label': label, 'position': [round(float(v), 5) for v in pw],
                    'box': {'size': [round(float(v), 4) for v in size], 'yaw_deg': round(yaw, 3)},
                    'pointable': not touchable, 'touchable': bool(touchable)})
    return {'format': 'deixis-room', 'version': 1, 'name': name,
            'placement': {'position': [float(v) for v in root[:3]], 'yaw_deg': float(root[3])},
            'objects': out}


def box_sizes(pts, touch, rng):
    sizes = []
    for i, p in enumerate(pts):
        nearest = min(np.linalg.norm(p - q) for j, q in enumerate(pts) if j != i)
        if touch[i]:
            e = min(rng.uniform(0.03, 0.07), 0.6 * nearest)
            sizes.append(np.array([e, e, e]))
        else:
            w = min(rng.uniform(0.15, 0.5), 0.6 * nearest)
            sizes.append(np.array([w, min(rng.uniform(0.15, 0.5), 0.6 * nearest), min(0.1, 0.6 * nearest)]))
    return sizes


def idle_glances(body, rng, seconds, noise=True):
    """Standing with the hand down, looking at random places (no deictic motion)."""
    n = int(round(seconds * FPS))
    t = np.arange(n) / FPS
    yaw = np.zeros(n)
    pitch = np.zeros(n)
    k = 0.3
    cur = np.zeros(2)
    while k < seconds - 0.6:
        goal = np.array([math.radians(rng.uniform(-60, 60)), math.radians(rng.uniform(-25, 15))])
        dur = rng.uniform(0.4, 0.8)
        u = min_jerk((t - k) / dur)[:, None]
        mask = t >= k
        val = cur + (goal - cur) * u
        yaw = np.where(mask, val[:, 0], yaw)
        pitch = np.where(mask, val[:, 1], pitch)
        cur = goal
        k += dur + rng.uniform(0.3, 1.5)
    # Back to straight ahead at the end, so the next take starts at rest.
    u = min_jerk((t - (seconds - 0.55)) / 0.5)[:, None]
    back = cur * (1 - u)
    yaw = np.where(t >= seconds - 0.55, back[:, 0], yaw)
    pitch = np.where(t >= seconds - 0.55, back[:, 1], pitch)
    head_rot = np.stack([head_rotation(y, e) for y, e in zip(yaw, pitch)])
    head_pos = body.neck_pivot + head_rot @ body.eye_offset
    tip = np.repeat(body.rest_tip[None], n, axis=0)
    hand_rot = np.repeat(np.array([[[0, 1, 0], [-1, 0, 0], [0, 0, 1]]], dtype=float), n, axis=0)
    hand_rot = np.stack([normalize(m) for m in hand_rot])
    hand_pos = tip - hand_rot @ body.tip_in_hand
    if noise:
        tip = tip + rng.normal(0, 0.0006, (n, 3))
        hand_pos = hand_pos + rng.normal(0, 0.0006, (n, 3))
        head_rot = small_rotations(n, math.radians(0.1), rng) @ head_rot
    return head_pos, matrix_to_quat(head_rot), hand_pos, matrix_to_quat(hand_rot), tip


def make_session(idx, person, height, style, rng, n_motions):
    s = height / 1.70
    body = Body(height)
    n = int(rng.integers(3, 9))
    pts, touch = layout(rng, n, s, n_close=int(rng.integers(1, 3)))
    sizes = box_sizes(pts, touch, rng)
    labels = list(rng.permutation(LABELS)[:n])
    ids = [f'{labels[i]}-{i}' for i in range(n)]
    # The avatar's room: the same objects elsewhere, some known by label only.
    apts, atouch = layout(rng, n, s, n_close=int(rng.integers(0, 2)), n_touch=sum(touch))
    order_t = [i for i in range(n) if atouch[i]]
    order_p = [i for i in range(n) if not atouch[i]]
    assign = {}
    for i in range(n):
        assign[i] = order_t.pop() if touch[i] else order_p.pop()
    asizes = box_sizes(apts, atouch, rng)
    a_ids = [ids[i] if rng.uniform() < 0.75 else f'other-{labels[i]}' for i in range(n)]
    user_root = (rng.uniform(-2, 2), 1.6 * s, rng.uniform(-2, 2), rng.uniform(-180, 180))
    avatar_root = (rng.uniform(-2, 2), 1.6 * s, rng.uniform(-2, 2), rng.uniform(-180, 180))
    user_room = room_json(f'user room {idx}', user_root,
                          [(ids[i], labels[i], pts[i], sizes[i], touch[i]) for i in range(n)])
    avatar_room = room_json(f'avatar room {idx}', avatar_root,
                            [(a_ids[i], labels[i], apts[assign[i]], asizes[assign[i]], touch[i]) for i in range(n)])

    # The motions.
    rows = []
    last_target = None

    def emit(head_pos, head_q, hand_pos, hand_q, tip, state, take, target_idx, user_t, avatar_t):
        for k in range(len(tip)):
            ti = target_idx[k]
            rows.append((head_pos[k], head_q[k], hand_pos[k], hand_q[k], tip[k], state[k], take,
                         ids[ti] if ti >= 0 else '', ('touching' if touch[ti] else 'pointing') if ti >= 0 else '',
                         user_t[k], avatar_t[k]))

    for m in range(n_motions):
        if rng.uniform() < 0.7:
            g = idle_glances(body, rng, rng.uniform(1.5, 4.0))
            k = len(g[0])
            ut = np.repeat((pts[last_target] if last_target is not None else np.array([0, 0, 1.5]))[None], k, 0)
            at = np.repeat((apts[assign[last_target]] if last_target is not None else np.array([0, 0, 1.5]))[None], k, 0)
            emit(*g, [STATES.index('Idle')] * k, -1, [-1] * k, ut, at)
        two = rng.uniform() < 0.35
        first = int(rng.integers(0, n))
        same_kind = [j for j in range(n) if touch[j] == touch[first] and j != first]
        targets = [first]
        if two and same_kind:
            targets.append(int(rng.choice(same_kind)))
        category = ('touch' if touch[first] else 'point') + ('_two' if len(targets) == 2 else '_one')
        take = generate_take(body, style, category, [pts[t] for t in targets], rng, person=person)
        k = take.n_frames
        target_idx = np.full(k, targets[0])
        if len(targets) == 2:
            switch = int(np.argmax(take.state == STATES.index('Transition')))
            target_idx[switch:] = targets[1]
        ut = np.stack([pts[t] for t in target_idx])
        at = np.stack([apts[assign[t]] for t in target_idx])
        emit(take.head_pos, take.head_quat, take.hand_pos, take.hand_quat, take.tip, take.state, m, target_idx, ut, at)
        last_target = targets[-1]
    return user_room, avatar_room, user_root, avatar_root, rows


def write_session(path, rows, user_root, avatar_root):
    ru = yaw_matrix(math.radians(user_root[3]))
    ra = yaw_matrix(math.radians(avatar_root[3]))
    ou, oa = np.asarray(user_root[:3]), np.asarray(avatar_root[:3])
    cols = (['frame', 'time'] + [f'head_{c}' for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')]
            + [f'hand_{c}' for c in ('px', 'py', 'pz', 'qx', 'qy', 'qz', 'qw')]
            + ['tip_px', 'tip_py', 'tip_pz', 'user_target_x', 'user_target_y', 'user_target_z',
               'avatar_target_x', 'avatar_target_y', 'avatar_target_z', 'state', 'take', 'true_object', 'true_action'])
    tmp = path + '.partial'
    with open(tmp, 'w') as f:
        f.write(','.join(cols) + '\n')
        for i, (hp, hq, wp, wq, tip, state, take, oid, action, ut, at) in enumerate(rows):
            vals = list(ou + ru @ hp) + list(matrix_to_quat(ru @ quat_to_matrix(hq))) + list(ou + ru @ wp) + \
                list(matrix_to_quat(ru @ quat_to_matrix(wq))) + list(ou + ru @ tip) + list(ou + ru @ ut) + list(oa + ra @ at)
            f.write(f'{i},{i / FPS:.6f},' + ','.join(f'{v:.7f}' for v in vals) +
                    f',{STATES[int(state)]},{take},{oid},{action}\n')
    os.replace(tmp, path)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--out', required=True)
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--people', type=int, default=6, help='the 3 test people, then more drawn alike')
    p.add_argument('--rooms', type=int, default=6, help='sessions (rooms) per person')
    p.add_argument('--motions', type=int, default=10, help='takes per session')
    a = p.parse_args(argv)
    os.makedirs(a.out, exist_ok=True)
    rng0 = np.random.default_rng([a.seed, 7777])
    people = []
    for k in range(a.people):
        h = TEST_HEIGHTS_M[k] if k < len(TEST_HEIGHTS_M) else float(np.random.default_rng([a.seed, 31, k]).uniform(1.55, 1.90))
        people.append((f'person-{k}-{int(round(h * 100))}', h, sample_style(rng0)))
    manifest = []
    for pi, (person, h, style) in enumerate(people):
        for r in range(a.rooms):
            rng = np.random.default_rng([a.seed, pi, r, 4242])
            idx = pi * a.rooms + r
            user_room, avatar_room, user_root, avatar_root, rows = make_session(idx, person, h, style, rng, a.motions)
            base = os.path.join(a.out, f'session-{idx:03d}')
            for suffix, room in (('user-room.json', user_room), ('avatar-room.json', avatar_room)):
                with open(f'{base}-{suffix}', 'w') as f:
                    json.dump(room, f, indent=1)
            write_session(base + '.csv', rows, user_root, avatar_root)
            manifest.append({'session': base + '.csv', 'user_room': f'{base}-user-room.json',
                             'avatar_room': f'{base}-avatar-room.json', 'height_m': h, 'person': person})
    with open(os.path.join(a.out, 'manifest.json'), 'w') as f:
        json.dump(manifest, f, indent=1)
    print(f'wrote {len(manifest)} sessions to {a.out}')


if __name__ == '__main__':
    sys.exit(main())
