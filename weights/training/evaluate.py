"""Writes weights/EVALUATION.md: the paper's Table 2 on the generated test people.

Each test take drives an avatar of the same height whose target comes from
another take of the same person and category (for two-target takes the
avatar's target moves with the user's transition). Errors are taken at the
user's completion states (first frame of each Hold), from the network's
output for that frame, in the avatar's root frame.

The shipped model and the official checkpoint run through the C++ path
(`deixis retarget`); the MLP baseline runs in PyTorch (rollout.py). The
official checkpoint is converted to a temporary file at run time with
weights/export.py and never stored.
"""
import argparse
import copy
import csv
import datetime
import glob
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch

from features import tip_from_output
from metrics import aim_straight_tip, pointing_errors, touching_error_cm
from model import make_model
from rollout import retarget
from session_csv import AVATAR_ROOT, USER_ROOT, write_session
from takes import STATES, completion_frames, read_take

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, '..', '..'))


GLIDE_FRAMES = 15   # the engine's target transition (engine/target_transition.hpp)


def stepped_targets(take, targets):
    """Targets as an application requests them: the new one from the Transition on."""
    track = np.repeat(targets[:1], take.n_frames, axis=0)
    if len(targets) == 2:
        switch = int(np.argmax(take.state == STATES.index('Transition')))
        track[switch:] = targets[1]
    return track


def glided(track):
    """What the engine makes of a stepped track: 15 frames linear from old to new."""
    out = track.copy()
    for k in range(1, len(track)):
        if np.linalg.norm(track[k] - track[k - 1]) > 0.05:
            for j in range(GLIDE_FRAMES):
                if k + j < len(track):
                    a = (j + 1) / GLIDE_FRAMES
                    out[k + j] = track[k - 1] + a * (track[k] - track[k - 1])
    return out


def with_target(take, target):
    t = copy.copy(take)
    t.target = target
    return t


def make_cases(folder):
    """[(person, take, avatar target track)], partner = next take with other targets.

    The take's target and the avatar's are stepped (see stepped_targets): the
    C++ path glides them itself; the PyTorch rollouts get the same glide.
    """
    cases = []
    for person_dir in sorted(glob.glob(os.path.join(folder, '*'))):
        takes = [read_take(f) for f in sorted(glob.glob(os.path.join(person_dir, '*.csv')))]
        by_cat = {}
        for t in takes:
            by_cat.setdefault(t.category, []).append(t)
        for cat in sorted(by_cat):
            group = by_cat[cat]
            for i, t in enumerate(group):
                for k in range(1, len(group)):
                    partner = group[(i + k) % len(group)]
                    if partner.extra['targets'] != t.extra['targets']:
                        break
                targets = lambda x: np.array([float(v) for v in x.extra['targets'].split()]).reshape(-1, 3)
                cases.append((t.person, with_target(t, stepped_targets(t, targets(t))),
                               stepped_targets(t, targets(partner))))
    return cases


def file_digest(path):
    import hashlib
    with open(path, 'rb') as f:
        return hashlib.sha256(f.read()).hexdigest()[:16]


CACHE = os.path.join(REPO, 'out', 'eval-cache')


def cli_outputs(cli, weights, cases, workdir, label, cache=CACHE):
    """The C++ path's outputs per case; kept under out/eval-cache/<weights digest>/ so that a
    rerun (or the naturalness evaluation) resumes instead of running the CLI again."""
    outs = []
    t0 = time.time()
    folder = os.path.join(cache, file_digest(weights)) if cache else None
    if folder:
        os.makedirs(folder, exist_ok=True)
    for n, (person, take, av_target) in enumerate(cases):
        cached = os.path.join(folder, f'{person}-{take.category}-{n:04d}.npy') if folder else None
        if cached and os.path.exists(cached):
            y = np.load(cached)
            if len(y) == take.n_frames:
                outs.append(y)
                continue
        session = os.path.join(workdir, 'session.csv')
        result = os.path.join(workdir, 'out.csv')
        write_session(session, take, av_target)
        cmd = [cli, 'retarget', session, '--weights', weights, '--out', result,
               '--user-height', f'{take.height_m:.4f}',
               '--user-root', ','.join(f'{v:g}' for v in USER_ROOT),
               '--avatar-root', ','.join(f'{v:g}' for v in AVATAR_ROOT),
               '--mode', 'touching' if take.touching else 'pointing', '--handedness', 'right']
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f'{" ".join(cmd)} failed ({done.returncode}): {done.stderr.strip()}')
        with open(result) as f:
            rows = list(csv.DictReader(f))
        outs.append(np.array([[float(r[f'y{i}']) for i in range(21)] for r in rows]))
        if cached:
            np.save(cached + '.tmp.npy', outs[-1])
            os.replace(cached + '.tmp.npy', cached)
        if n % 25 == 0 or n == len(cases) - 1:
            print(f'\r  {label}: {n + 1}/{len(cases)} takes ({time.time() - t0:.0f} s)', end='', flush=True)
    print()
    return outs


def input_kind_of_state(state):
    """'posrot' for a state dict trained on section 5.1.1's pos-rot input, else 'angle'."""
    w = state.get('angle_encoder.w_l1', state.get('angle_encoder.l1.weight'))
    n = w.shape[1] if w.dim() == 3 else w.shape[1] - 3
    return 'posrot' if n == 21 else 'angle'


def torch_outputs(state_dict_path, kind, cases):
    state = torch.load(state_dict_path, map_location='cpu')
    if isinstance(state, dict) and 'state_dict' in state:
        state = state['state_dict']
    model = make_model(kind, input_kind_of_state(state))
    model.load_state_dict(state)
    users = [with_target(c[1], glided(c[1].target)) for c in cases]
    return retarget(model, users, [glided(c[2]) for c in cases], [c[1].height_m for c in cases])


def errors_from_outputs(cases, outputs):
    """Per case, the (person, touching, HE, VE, PE) at each completion frame."""
    res = []
    for (person, take, av_t), y in zip(cases, outputs):
        for f in completion_frames(take):
            head, tip = y[f, 6:9], tip_from_output(y[f])
            res.append(_error_row(person, take.touching, head, tip, glided(av_t)[f]))
    return res


def _error_row(person, touching, head, tip, target):
    if touching:
        return (person, True, np.nan, np.nan, float(touching_error_cm(tip, target)))
    he, ve = pointing_errors(head, tip, target)
    return (person, False, float(he), float(ve), np.nan)


def baseline_errors(cases, kind):
    res = []
    for person, take, av_t in cases:
        for f in completion_frames(take):
            if kind == 'copy':
                head, tip = take.head_pos[f], take.tip[f]
            else:
                head, tip = np.zeros(3), aim_straight_tip(take.height_m, av_t[f])
            res.append(_error_row(person, take.touching, head, tip, av_t[f]))
    return res


def summarize(rows, people):
    out = {}
    for p in people:
        sel = [r for r in rows if r[0] == p]
        he = [r[2] for r in sel if not r[1]]
        ve = [r[3] for r in sel if not r[1]]
        pe = [r[4] for r in sel if r[1]]
        out[p] = (np.mean(he), np.mean(ve), np.mean(pe), len(he), len(pe))
    return out


def verdict(table, people):
    """The issue's targets: <= 3 deg HE, 4 deg VE, 6 cm PE, and within 1 deg / 1 cm of official."""
    rows = dict(table)
    ours = table[0][1] if table and not table[0][0].startswith('official') else None
    official = next((v for k, v in table if k.startswith('official')), None)
    if ours is None:
        return []
    out = ['', '## Against the targets', '']
    for p in people:
        he, ve, pe = ours[p][:3]
        line = (f'- {p}: HE {he:.2f} ({"ok" if he <= 3 else "above 3"}), VE {ve:.2f} '
                f'({"ok" if ve <= 4 else "above 4"}), PE {pe:.2f} ({"ok" if pe <= 6 else "above 6"})')
        if official is not None:
            d = [ours[p][i] - official[p][i] for i in range(3)]
            line += (f'; minus official: HE {d[0]:+.2f}, VE {d[1]:+.2f}, PE {d[2]:+.2f} '
                     f'({"within" if max(d[0], d[1]) <= 1 and d[2] <= 1 else "not within"} 1 deg / 1 cm)')
        out.append(line)
    del rows
    return out


def issue_bounds(table, people, candidate_prefix, present=('test-161', 'test-172', 'test-179')):
    """Issue 16's bounds for a candidate row: PE <= 3.5 cm on every test person, HE and VE no
    more than 0.2 deg above today's model (the first row) on the present test people."""
    today = table[0]
    ours = next((r for r in table if r[0].startswith(candidate_prefix)), None)
    if ours is None or today is ours:
        return []
    out = ['', f"## Against issue 16's bounds ({ours[0]} against {today[0]})", '']
    ok = True
    for p in people:
        he, ve, pe = ours[1][p][:3]
        line = f'- {p}: PE {pe:.2f} cm ({"ok" if pe <= 3.5 else "above 3.5"})'
        ok &= pe <= 3.5
        if p in present:
            dhe, dve = he - today[1][p][0], ve - today[1][p][1]
            line += (f'; HE {he:.2f} ({dhe:+.2f} against today), VE {ve:.2f} ({dve:+.2f})'
                     f' ({"ok" if max(dhe, dve) <= 0.2 else "more than 0.2 deg worse"})')
            ok &= max(dhe, dve) <= 0.2
        out.append(line)
    out.append(f'- intention bounds: {"met" if ok else "not met"} (the jerk bound is in the smoothness table)')
    return out


def provenance_note(weights_path):
    path = os.path.splitext(weights_path)[0] + '.provenance.json'
    if not os.path.exists(path):
        return []
    import json
    with open(path) as f:
        prov = json.load(f)
    t = prov['training']
    return ['', '## The shipped model', '',
            f"- trained in {t['train_seconds'] / 60:.1f} min ({t['epochs_done']} epochs, "
            f"{t['threads']} thread, on a 2-core machine shared with other jobs), final losses: "
            + ', '.join(f'{k} {v:.4f}' for k, v in t['final_losses'].items()),
            f"- command: `{t['command']}`",
            f"- deviation from the paper's recipe: {t['deviation']}"]


def markdown(table, people, notes):
    head = '| Person | Method | HE [deg] | VE [deg] | PE [cm] |\n|---|---|---:|---:|---:|\n'
    lines = []
    for p in people:
        for name, summary in table:
            he, ve, pe, _, _ = summary[p]
            lines.append(f'| {p} | {name} | {he:.2f} | {ve:.2f} | {pe:.2f} |')
    return head + '\n'.join(lines) + '\n\n' + notes


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--takes', default=os.path.join(REPO, 'out', 'takes-v4', 'test'))
    p.add_argument('--cli', default=os.path.join(REPO, 'build-eval', 'cli', 'deixis'))
    p.add_argument('--weights', default=os.path.join(REPO, 'weights', 'deixis-default.bin'),
                   help='shipped model, run through the C++ path')
    p.add_argument('--label', default='deixis default', help="the --weights model's name in the table")
    p.add_argument('--moe-pt', help='state dict of the shipped model, for the PyTorch cross-check')
    p.add_argument('--mlp', help='state dict of the MLP baseline (PyTorch)')
    p.add_argument('--moe-posrot', help="state dict of the pos-rot MoE (section 5.1.1's ablation, PyTorch)")
    p.add_argument('--mlp-posrot', help='state dict of the pos-rot MLP (PyTorch)')
    p.add_argument('--extra-weights', action='append', default=[],
                   help='LABEL=FILE.bin: a further model through the C++ path (e.g. the previous default)')
    p.add_argument('--bounds-for', help="label prefix of a further row to check against issue 16's bounds "
                                         "(today's model: the --weights row)")
    p.add_argument('--official', default='/work/shared/official/ismar2023-right.pt')
    p.add_argument('--out', default=os.path.join(REPO, 'weights', 'EVALUATION.md'))
    p.add_argument('--notes', action='append', default=[],
                   help='markdown file appended to the report (repeatable: how the model was chosen, naturalness)')
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    t0 = time.time()
    cases = make_cases(a.takes)
    people = sorted({c[0] for c in cases})
    n_cs = sum(len(completion_frames(c[1])) for c in cases)
    print(f'{len(cases)} test takes, {n_cs} completion states, people: {", ".join(people)}', flush=True)
    table, notes = [], []
    use_cli = os.path.exists(a.cli)
    if not use_cli:
        notes.append(f'- `{a.cli}` not found: network rows ran in PyTorch (rollout.py), not the C++ path.')
    with tempfile.TemporaryDirectory() as work:
        if use_cli:
            table.append((f'{a.label} (C++)', summarize(errors_from_outputs(
                cases, cli_outputs(a.cli, a.weights, cases, work, 'shipped')), people)))
        elif a.moe_pt:
            table.append((f'{a.label} (PyTorch)', summarize(errors_from_outputs(
                cases, torch_outputs(a.moe_pt, 'moe', cases)), people)))
        if a.moe_pt and use_cli:
            table.append((f'{a.label} (PyTorch rollout, cross-check)', summarize(
                errors_from_outputs(cases, torch_outputs(a.moe_pt, 'moe', cases)), people)))
        if os.path.exists(a.official):
            if use_cli:
                converted = os.path.join(work, 'official.bin')
                subprocess.run([sys.executable, os.path.join(REPO, 'weights', 'export.py'), a.official,
                                '--bin', converted], check=True, capture_output=True)
                outs = cli_outputs(a.cli, converted, cases, work, 'official')
                table.append(('official ISMAR 2023 right (C++)', summarize(
                    errors_from_outputs(cases, outs), people)))
            else:
                table.append(('official ISMAR 2023 right (PyTorch)', summarize(errors_from_outputs(
                    cases, torch_outputs(a.official, 'moe', cases)), people)))
        else:
            notes.append(f'- {a.official} absent: no official-checkpoint row.')
        for spec in a.extra_weights:
            label, path = spec.split('=', 1)
            if use_cli:
                table.append((f'{label} (C++)', summarize(errors_from_outputs(
                    cases, cli_outputs(a.cli, path, cases, work, label)), people)))
        for label, path, kind in (('MLP baseline (PyTorch)', a.mlp, 'mlp'),
                                  ('MoE, pos-rot input (PyTorch)', a.moe_posrot, 'moe'),
                                  ('MLP, pos-rot input (PyTorch)', a.mlp_posrot, 'mlp')):
            if path:
                table.append((label, summarize(errors_from_outputs(
                    cases, torch_outputs(path, kind, cases)), people)))
    table.append(("copy the user's motion", summarize(baseline_errors(cases, 'copy'), people)))
    table.append(('aim the straight arm at the target', summarize(baseline_errors(cases, 'aim'), people)))
    counts = summarize(baseline_errors(cases, 'copy'), people)
    notes += verdict(table, people)
    if a.bounds_for:
        notes += issue_bounds(table, people, a.bounds_for)
    notes += provenance_note(a.weights)
    intro = (
        '# Evaluation\n\n'
        f'Written by `weights/training/evaluate.py` on {datetime.date.today().isoformat()} '
        f'({time.time() - t0:.0f} s). Test people: generated takes (`generator.py`) of '
        f'{", ".join(people)} with styles never used in training; every take drives an avatar '
        'of the same height whose target comes from another take of the same person and '
        'category. Errors at the completion states (first Hold frame), from the network output '
        'in the avatar\'s root frame: HE/VE = angle between eye-fingertip ray and head-target '
        'vector on the horizontal / sagittal projection (pointing), PE = fingertip-target '
        'distance (touching).\n\n'
        + ''.join(f'- {p}: {counts[p][3]} pointing and {counts[p][4]} touching completion states\n'
                  for p in people) + '\n')
    text = intro + markdown(table, people, '\n'.join(notes) + '\n')
    text += (
        '\nNotes: the sagittal projection Ps(v) = (0, v.y, v.z) of the root frame stretches '
        'vertical angles for targets far to the side (at 70 deg azimuth a 1 deg elevation '
        'error reads as about 3 deg), so VE is larger than HE for every method. The '
        "baselines: 'copy' puts the user's own head and fingertip (root frame) on the avatar; "
        "'aim' holds the straight arm from the shoulder (weights/training/body.py) toward the "
        "avatar's target with the head upright. The MLP baseline is the same size without "
        'experts or gating (section 5.1.1); its command and budget are in the notes below.\n')
    for path in a.notes:
        with open(path) as f:
            text += '\n' + f.read()
    tmp = a.out + '.tmp'
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, a.out)
    print(text)


if __name__ == '__main__':
    sys.exit(main())
