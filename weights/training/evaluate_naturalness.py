"""The rest of section 5's evaluation: naturalness (FMD, Table 3), smoothness, hand rotation.

    evaluate_naturalness.py [--takes out/takes-v4/test] [--train-takes out/takes-v4/train/train-170]
        [--weights W.bin] [--moe-pt M.pt] [--mlp MLP.pt] [--moe-posrot P.pt] [--mlp-posrot Q.pt]
        [--out out/naturalness.md]

- Naturalness: the clip autoencoder (naturalness.py) is trained on the 170 cm
  person's takes scaled by 0.9, 1 and 1.1 (test people as validation) and kept
  in out/naturalness/ (a rerun resumes); every method retargets every test
  take (the cases of evaluate.py) and its head and right-hand motion is cut
  into clips; FMD between the person's own takes and the method's avatar, per
  test person; the floor is the FMD between two halves of the person's takes
  (odd against even).
- Smoothness: RMS and 99th percentile of the third difference of the head,
  wrist and fingertip positions, mm per frame^3, over every frame of every
  case; the user's own motion beside it.
- Hand rotation (Figure 7): pointing takes whose hand is turned by an offset
  about one of its axes as it leaves its rest (the fingertip kept, so it stays
  on the eye-target ray); the avatar's ray error at the completion states and
  its frame-to-frame jitter over the Hold frames, angle against pos-rot input.

Network rows run through the C++ path (`deixis retarget`, cached by
evaluate.py) where a .bin is given, PyTorch (rollout.py) otherwise; the IK
avatar through build-eval/tests/ik_avatar. Deterministic (fixed seeds, one
thread).
"""
import argparse
import copy
import glob
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch

import naturalness as N
from body import Body
from evaluate import REPO, cli_outputs, glided, make_cases, torch_outputs
from features import matrix_to_quat, normalize, quat_to_matrix
from generator import TRAINING_STYLE, hand_rotations
from metrics import aim_straight_tip
from pairing import scaled
from takes import STATES, completion_frames, read_take

AE_EPOCHS = 20


def log(msg):
    print(msg, flush=True)


# ---------------------------------------------------------------- motions per method

def motions_from_outputs(outputs):
    return [N.motion_from_output(y) for y in outputs]


def axis_angle_matrix(axis, angle):
    """Rodrigues: rotations [n, 3, 3] about unit axes [n, 3] by angles [n]."""
    k = normalize(axis)
    kx = np.zeros(k.shape[:-1] + (3, 3))
    kx[..., 0, 1], kx[..., 0, 2], kx[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    kx[..., 1, 0], kx[..., 2, 0], kx[..., 2, 1] = k[..., 2], -k[..., 1], k[..., 0]
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def engagement(take):
    """0 with the hand at rest, 1 from the first completion state's distance on."""
    moved = np.linalg.norm(take.tip - take.tip[0], axis=1)
    cs = completion_frames(take)
    full = moved[cs[0]] if cs else moved.max()
    return np.clip(moved / max(full, 1e-6), 0.0, 1.0)


def ik_effectors(take, avatar_target):
    """The paper's IK comparison: the user's head and fingertip keep their angles to the
    target, carried over to the avatar's target (a rotation about the head taking the
    user's head-target direction to the avatar's), applied in proportion to how far the
    hand has left its rest, so that the idle avatar stands as the user does."""
    head, tip, hand = take.head_pos, take.tip, take.hand_pos
    r_head, r_hand = quat_to_matrix(take.head_quat), quat_to_matrix(take.hand_quat)
    u = normalize(glided(take.target) - head)
    v = normalize(avatar_target - head)
    axis = np.cross(u, v)
    angle = np.arctan2(np.linalg.norm(axis, axis=1), np.sum(u * v, axis=1)) * engagement(take)
    small = np.linalg.norm(axis, axis=1) < 1e-9
    axis[small] = [0.0, 1.0, 0.0]
    r = axis_angle_matrix(axis, angle)
    tip_local = np.einsum('nji,nj->ni', r_hand, tip - hand)
    new_tip = head + np.einsum('nij,nj->ni', r, tip - head)
    new_head_rot, new_hand_rot = r @ r_head, r @ r_hand
    new_hand = new_tip - np.einsum('nij,nj->ni', new_hand_rot, tip_local)
    return np.concatenate([new_head_rot[:, :, 2], new_head_rot[:, :, 1], head,
                           new_hand_rot[:, :, 2], new_hand_rot[:, :, 1], new_hand, tip_local], axis=1)


def ik_motions(tool, cases):
    out = []
    t0 = time.time()
    for n, (_, take, av_t) in enumerate(cases):
        y = ik_effectors(take, glided(av_t))
        text = '\n'.join(','.join(f'{v:.7f}' for v in row) for row in y) + '\n'
        done = subprocess.run([tool, f'{take.height_m:.4f}'], input=text, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f'{tool} failed ({done.returncode}): {done.stderr.strip()}')
        a = np.array([[float(v) for v in line.split(',')] for line in done.stdout.strip().split('\n')[1:]])
        out.append(N.motion_from_poses(a[:, 0:3], quat_to_matrix(a[:, 3:7]), a[:, 7:10],
                                       quat_to_matrix(a[:, 10:14]), a[:, 14:17]))
        if n % 50 == 0 or n == len(cases) - 1:
            print(f'\r  IK avatar: {n + 1}/{len(cases)} takes ({time.time() - t0:.0f} s)', end='', flush=True)
    print()
    return out


def aim_motions(cases):
    """The 'aim' baseline as a motion: head upright at the root, the straight arm at the target."""
    out = []
    for _, take, av_t in cases:
        body = Body(take.height_m)
        tip = aim_straight_tip(take.height_m, glided(av_t))
        rot = hand_rotations(tip, body.right_shoulder, np.ones(len(tip)), TRAINING_STYLE, take.touching)
        hand = tip - rot @ body.tip_in_hand
        eye = np.broadcast_to(np.eye(3), (len(tip), 3, 3))
        out.append(N.motion_from_poses(np.zeros_like(tip), eye, hand, rot, tip))
    return out


# ---------------------------------------------------------------- autoencoder

def clips_of(motions):
    parts = [N.segment(m) for m in motions]
    return np.concatenate(parts) if parts else np.zeros((0, N.CLIP_FRAMES, N.CHANNELS))


def autoencoder(train_folder, test_cases, work, epochs=AE_EPOCHS):
    """Trained (or resumed) autoencoder and its reconstruction errors, train and validation."""
    takes = [read_take(f) for f in sorted(glob.glob(os.path.join(train_folder, '*.csv')))]
    train = clips_of([N.motion_from_take(scaled(t, s)) for t in takes for s in (0.9, 1.0, 1.1)])
    val = clips_of([N.motion_from_take(c[1]) for c in test_cases])
    path = os.path.join(work, 'autoencoder.pt')
    state = torch.load(path) if os.path.exists(path) else None
    if state is not None and state['epoch'] >= epochs:
        model = N.ClipAutoencoder()
        model.load_state_dict(state['model'])
    else:
        log(f'autoencoder: {len(train)} training clips ({len(takes)} takes x 3 scales), {len(val)} validation')
        for epoch, model, opt in N.train_autoencoder(train, val, epochs, seed=1, log=log, state=state):
            tmp = path + '.tmp'
            torch.save({'model': model.state_dict(), 'opt': opt.state_dict(), 'epoch': epoch}, tmp)
            os.replace(tmp, path)
    errors = {'train': N.reconstruction_errors(train, N.reconstruct(model, train)),
              'validation': N.reconstruction_errors(val, N.reconstruct(model, val))}
    return model, errors, (len(train), len(val))


# ---------------------------------------------------------------- hand rotation

OFFSETS_DEG = (-45, -30, -15, 15, 30, 45)
AXES = ('right (fingers)', 'up (back of hand)', 'forward (thumb)')


def rotated_hand(take, axis, offset_deg):
    """The take with its hand turned about its own axis by offset * engagement; tip kept."""
    r_hand = quat_to_matrix(take.hand_quat)
    tip_local = np.einsum('nji,nj->ni', r_hand, take.tip - take.hand_pos)
    local_axis = np.zeros((take.n_frames, 3))
    local_axis[:, axis] = 1.0
    turn = axis_angle_matrix(local_axis, np.radians(offset_deg) * engagement(take))
    new_rot = r_hand @ turn
    out = copy.copy(take)
    out.hand_quat = matrix_to_quat(new_rot)
    out.hand_pos = take.tip - np.einsum('nij,nj->ni', new_rot, tip_local)
    return out


def ray_errors(cases, outputs):
    """Mean 3D angle (deg) between the avatar's eye-fingertip ray and its head-target
    direction at the completion states, and the RMS frame-to-frame turn of the ray over
    the Hold frames (deg per frame)."""
    from features import tip_from_output
    err, jit = [], []
    hold = STATES.index('Hold')
    for (_, take, av_t), y in zip(cases, outputs):
        ray = normalize(tip_from_output(y) - y[:, 6:9])
        want = normalize(glided(av_t) - y[:, 6:9])
        ang = np.degrees(np.arccos(np.clip(np.sum(ray * want, axis=1), -1, 1)))
        err += [ang[f] for f in completion_frames(take)]
        step = np.degrees(np.arccos(np.clip(np.sum(ray[1:] * ray[:-1], axis=1), -1, 1)))
        in_hold = (take.state[1:] == hold) & (take.state[:-1] == hold)
        jit += list(step[in_hold])
    return float(np.mean(err)), float(np.sqrt(np.mean(np.square(jit))))


def hand_rotation_table(cases, models, work):
    """{label: {(axis, offset): (error, jitter)}} over the pointing cases; cached in work/
    per model file, so a rerun does not roll the models out again."""
    import json
    from evaluate import file_digest
    point = [c for c in cases if c[1].category == 'point_one']
    out = {}
    for label, (path, kind) in models.items():
        cached = os.path.join(work, f'hand-rotation-{file_digest(path)}-{len(point)}.json')
        if os.path.exists(cached):
            with open(cached) as f:
                out[label] = {(None if a < 0 else a, o): tuple(v) for a, o, v in json.load(f)}
            continue
        res = {}
        res[(None, 0)] = ray_errors(point, torch_outputs(path, kind, point))
        for a in range(3):
            for off in OFFSETS_DEG:
                turned = [(p, rotated_hand(t, a, off), av) for p, t, av in point]
                res[(a, off)] = ray_errors(turned, torch_outputs(path, kind, turned))
            log(f'  hand rotation, {label}: axis {AXES[a]} done')
        out[label] = res
        with open(cached + '.tmp', 'w') as f:
            json.dump([[-1 if a is None else a, o, list(v)] for (a, o), v in res.items()], f)
        os.replace(cached + '.tmp', cached)
    return out, len(point)


# ---------------------------------------------------------------- report

def jerk_stats(motions):
    out = []
    for a, b in N.POSITION_SLICES:
        j = np.concatenate([N.jerk_mm(m[:, a:b]) for m in motions])
        out.append((float(np.sqrt(np.mean(j ** 2))), float(np.percentile(j, 99))))
    return out


def speed_rms(motions):
    v = np.concatenate([1000.0 * np.linalg.norm(np.diff(m[:, 18:21], axis=0), axis=1) for m in motions])
    return float(np.sqrt(np.mean(v ** 2)))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--takes', default=os.path.join(REPO, 'out', 'takes-v4', 'test'))
    p.add_argument('--train-takes', default=os.path.join(REPO, 'out', 'takes-v4', 'train', 'train-170'))
    p.add_argument('--cli', default=os.path.join(REPO, 'build-eval', 'cli', 'deixis'))
    p.add_argument('--ik-tool', default=os.path.join(REPO, 'build-eval', 'tests', 'ik_avatar'))
    p.add_argument('--weights', action='append', default=[],
                   help='LABEL=FILE.bin: a model through the C++ path (repeatable)')
    p.add_argument('--official', default='/work/shared/official/ismar2023-right.pt')
    p.add_argument('--moe-pt', help='state dict of our angle-input model (hand-rotation test)')
    p.add_argument('--mlp', help='state dict of the MLP baseline (angle input)')
    p.add_argument('--moe-posrot', help='state dict of the pos-rot MoE (ablation)')
    p.add_argument('--mlp-posrot', help='state dict of the pos-rot MLP (ablation)')
    p.add_argument('--ae-epochs', type=int, default=AE_EPOCHS)
    p.add_argument('--work', default=os.path.join(REPO, 'out', 'naturalness'))
    p.add_argument('--out', default=os.path.join(REPO, 'out', 'naturalness.md'))
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    t0 = time.time()
    os.makedirs(a.work, exist_ok=True)
    cases = make_cases(a.takes)
    people = sorted({c[0] for c in cases})
    log(f'{len(cases)} test takes, people: {", ".join(people)}')
    model, ae_errors, ae_counts = autoencoder(a.train_takes, cases, a.work, a.ae_epochs)

    methods = []      # (label, motions per case)
    with tempfile.TemporaryDirectory() as tmp:
        for spec in a.weights:
            label, path = spec.split('=', 1)
            methods.append((label + ' (C++)', motions_from_outputs(cli_outputs(a.cli, path, cases, tmp, label))))
        if os.path.exists(a.official):
            conv = os.path.join(tmp, 'official.bin')
            subprocess.run([sys.executable, os.path.join(REPO, 'weights', 'export.py'), a.official, '--bin', conv],
                           check=True, capture_output=True)
            methods.append(('official ISMAR 2023 right (C++)',
                            motions_from_outputs(cli_outputs(a.cli, conv, cases, tmp, 'official'))))
    for label, path, kind in (('MLP baseline, angle (PyTorch)', a.mlp, 'mlp'),
                              ('MoE, pos-rot (PyTorch)', a.moe_posrot, 'moe'),
                              ('MLP, pos-rot (PyTorch)', a.mlp_posrot, 'mlp')):
        if path:
            log(f'  {label}: rollout')
            methods.append((label, motions_from_outputs(torch_outputs(path, kind, cases))))
    if os.path.exists(a.ik_tool):
        methods.append(('IK avatar (ik/, CCD)', ik_motions(a.ik_tool, cases)))
    methods.append(("copy the user's motion", [N.motion_from_take(c[1]) for c in cases]))
    methods.append(('aim the straight arm at the target', aim_motions(cases)))

    user = [N.motion_from_take(c[1]) for c in cases]
    lines = ['## Naturalness (Table 3): Fréchet Motion Distance', '']
    (tp, tr), (vp, vr) = ae_errors['train'], ae_errors['validation']
    lines += [
        f'Clip autoencoder (`naturalness.py`: two strided 1D convolutions, 21 channels -> 64 -> '
        f'16 x 8 steps; features: each channel\'s mean and spread over the steps, 32 numbers): trained {a.ae_epochs} epochs on {ae_counts[0]} clips of the 170 cm person '
        f'(scales 0.9, 1, 1.1), validated on {ae_counts[1]} clips of the test people. '
        f'Reconstruction error per frame: train {tp:.2f} cm / {tr:.2f} deg, validation {vp:.2f} cm / '
        f'{vr:.2f} deg (the paper: 1.24 cm / 2.16 deg and 5.25 cm / 10.56 deg).', '']
    header = '| Method | ' + ' | '.join(people) + ' |'
    lines += ['FMD between the avatar\'s motion on the odd-numbered test cases of a person and that '
              'person\'s even-numbered takes; the floor row is the odd-numbered takes themselves (copying '
              'the user gives exactly that row).', '', header, '|---|' + '---:|' * len(people)]
    # Reference: the person's even-numbered takes; every method is scored on its avatar for
    # the odd-numbered cases, and the floor is the odd-numbered takes themselves (the same
    # number of clips on every row, so the rows compare).
    reference, odd = {}, {}
    for person in people:
        idx = [i for i, c in enumerate(cases) if c[0] == person]
        reference[person] = N.features(model, clips_of([user[i] for k, i in enumerate(idx) if k % 2 == 0]))
        odd[person] = [i for k, i in enumerate(idx) if k % 2 == 1]
    lines.append('| ground truth: the odd takes themselves (floor) | '
                 + ' | '.join(f'{N.fmd(reference[p], N.features(model, clips_of([user[i] for i in odd[p]]))):.2f}'
                              for p in people) + ' |')
    for label, motions in methods:
        if label.startswith('copy'):
            continue                     # the user's own takes: the floor row by construction
        row = [N.fmd(reference[p], N.features(model, clips_of([motions[i] for i in odd[p]]))) for p in people]
        lines.append(f'| {label} | ' + ' | '.join(f'{v:.2f}' for v in row) + ' |')
    lines += ['', 'The paper\'s Table 3 (reference; their data, their autoencoder): MoE angle 5.27 / 6.29 / '
              '13.29, MLP angle 6.85 / 6.22 / 13.09, consumer-grade IK 30.23 / 32.85 / 21.64 at 161 / 172 / '
              '179 cm. FMD depends on the feature space, so only the ordering compares across tables.', '']

    lines += ['## Smoothness', '',
              'Third difference of the position per frame (jerk), mm/frame^3, over every frame of every '
              'test case: RMS (99th percentile). Fingertip speed: RMS mm/frame.', '',
              '| Person | Motion | head | wrist | fingertip | tip speed |', '|---|---|---:|---:|---:|---:|']
    smooth_rows = [("the user's own motion", user)] + [m for m in methods if m[0].endswith('(C++)')
                                                       or m[0].startswith('IK')]
    for person in people + ['all']:
        for label, motions in smooth_rows:
            sel = [m for m, c in zip(motions, cases) if person == 'all' or c[0] == person]
            j = jerk_stats(sel)
            lines.append(f'| {person} | {label} | ' + ' | '.join(f'{r:.1f} ({q:.1f})' for r, q in j)
                         + f' | {speed_rms(sel):.1f} |')
    lines.append('')

    if a.moe_pt and a.moe_posrot:
        table, n_point = hand_rotation_table(cases, {'angle': (a.moe_pt, 'moe'), 'pos-rot': (a.moe_posrot, 'moe')},
                                             a.work)
        lines += ['## Hand rotation (Figure 7)', '',
                  f'{n_point} pointing takes of the test people; the hand turned about one of its axes by '
                  'the offset as it leaves its rest (in proportion to the fingertip\'s way from rest to the '
                  'completion state), the fingertip kept on its path, so the eye-fingertip ray is the '
                  'user\'s. Avatar ray error: 3D angle between its eye-fingertip ray and its head-target '
                  'direction at the completion states (deg); jitter: RMS turn of the ray from frame to frame '
                  'over the Hold frames (deg/frame). MoE models in PyTorch (rollout.py).', '',
                  '| Hand axis | Offset [deg] | angle: error | angle: jitter | pos-rot: error | pos-rot: jitter |',
                  '|---|---:|---:|---:|---:|---:|']
        e0, j0 = table['angle'][(None, 0)]
        f0, k0 = table['pos-rot'][(None, 0)]
        lines.append(f'| none | 0 | {e0:.2f} | {j0:.3f} | {f0:.2f} | {k0:.3f} |')
        for ax in range(3):
            for off in OFFSETS_DEG:
                e, j = table['angle'][(ax, off)]
                f, k = table['pos-rot'][(ax, off)]
                lines.append(f'| {AXES[ax]} | {off:+d} | {e:.2f} | {j:.3f} | {f:.2f} | {k:.3f} |')
        lines += ['', 'The angle input does not see the hand\'s rotation at all (the 12 angles come from '
                  'the head, the fingertip and the target), so its rows equal the unrotated one by '
                  'construction; the pos-rot input reads the wrist\'s position and 6D rotation.', '']
    lines.append(f'(`evaluate_naturalness.py`, {time.time() - t0:.0f} s.)')
    text = '\n'.join(lines) + '\n'
    tmp = a.out + '.tmp'
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, a.out)
    print(text)


if __name__ == '__main__':
    sys.exit(main())
