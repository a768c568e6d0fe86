"""Scores a run's snapshots on validation takes (never the test people) to choose the model.

    choose.py RUN_DIR [--val ../../out/takes-val4/train] [--reference LABEL=weights.json|.pt ...]
        [--out RUN_DIR/validation.md]   (another --val: RUN_DIR/validation-SET.md, cache RUN_DIR/validation-SET/)

Every OUT/snapshots/epoch-*.pt (train.py --snapshot-every-min) and the run's
last checkpoint are rolled out in PyTorch (rollout.py; the C++ path gives the
same numbers to 0.01, see EVALUATION.md) on the validation people's takes, as
evaluate.py does for the test people. Per validation person: HE, VE
(pointing), PE (touching); over all: the fingertip's jerk (RMS third
difference, mm/frame^3). Score = mean HE / 3 + mean VE / 4 + worst PE / 6
(the worst body size, since the model must hold for every one). Results are
cached per snapshot (OUT/validation/), so a rerun only scores new snapshots.
"""
import argparse
import glob
import json
import os
import sys

import numpy as np
import torch

import naturalness as N
from evaluate import errors_from_outputs, make_cases, summarize, torch_outputs
from model import make_model

HERE = os.path.dirname(os.path.abspath(__file__))


def state_from_weights_json(path):
    """A state dict from weights/*.json (official tensor names; BN counters filled in)."""
    with open(path) as f:
        doc = json.load(f)
    model = make_model('moe')
    state = model.state_dict()
    for t in doc['tensors']:
        state[t['name']] = torch.tensor(t['data'], dtype=torch.float32).reshape(t['shape'])
    return state


def snapshot_state(path):
    st = torch.load(path, map_location='cpu')
    weights = st['ema'] if st.get('ema') is not None else st['model']
    return weights, st['epoch'], st['elapsed'], st['args']


def score(cases, people, state, kind, tmp):
    torch.save(state, tmp)
    outs = torch_outputs(tmp, kind, cases)
    summary = summarize(errors_from_outputs(cases, outs), people)
    he = float(np.mean([summary[p][0] for p in people]))
    ve = float(np.mean([summary[p][1] for p in people]))
    pe = {p: float(summary[p][2]) for p in people}
    jerk = np.concatenate([N.jerk_mm(N.motion_from_output(y)[:, 18:21]) for y in outs])
    return {'he': he, 've': ve, 'pe': pe, 'pe_worst': max(pe.values()),
            'tip_jerk_rms': float(np.sqrt(np.mean(jerk ** 2))), 'tip_jerk_p99': float(np.percentile(jerk, 99)),
            'score': he / 3 + ve / 4 + max(pe.values()) / 6}


DEFAULT_VAL = os.path.join(HERE, '..', '..', 'out', 'takes-val4', 'train')


def val_tag(val):
    """'' for the default validation set, else '-' and the set's folder name (takes-val5/train -> -takes-val5)."""
    val = os.path.normpath(os.path.abspath(val))
    if val == os.path.normpath(os.path.abspath(DEFAULT_VAL)):
        return ''
    parts = val.split(os.sep)
    name = parts[-2] if parts[-1] == 'train' and len(parts) > 1 else parts[-1]
    return '-' + ''.join(ch if ch.isalnum() or ch in '-_.' else '_' for ch in name)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('run')
    p.add_argument('--val', default=DEFAULT_VAL, help='validation takes (each set has its own cache and table)')
    p.add_argument('--reference', action='append', default=[], help='LABEL=FILE (.json weights or .pt state dict)')
    p.add_argument('--out')
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    cases = make_cases(a.val)
    people = sorted({c[0] for c in cases})
    print(f'{len(cases)} validation takes: {", ".join(people)}', flush=True)
    # One cache (and table) per validation set: the default set's keep their old names.
    tag = val_tag(a.val)
    cache_dir = os.path.join(a.run, 'validation' + tag)
    os.makedirs(cache_dir, exist_ok=True)
    tmp = os.path.join(cache_dir, 'state.tmp.pt')
    rows = []
    for label, path in (r.split('=', 1) for r in a.reference):
        cached = os.path.join(cache_dir, f'ref-{label}.json')
        if not os.path.exists(cached):
            state = state_from_weights_json(path) if path.endswith('.json') else torch.load(path, map_location='cpu')
            res = score(cases, people, state, 'moe', tmp)
            with open(cached, 'w') as f:
                json.dump(res, f)
        with open(cached) as f:
            rows.append((label, None, None, json.load(f)))
    snaps = sorted(glob.glob(os.path.join(a.run, 'snapshots', 'epoch-*.pt')))
    if os.path.exists(os.path.join(a.run, 'training.json')):
        snaps.append(os.path.join(a.run, 'checkpoint.pt'))     # the end of the run
    seen = set()
    for path in snaps:
        cached = os.path.join(cache_dir, os.path.basename(path).replace('.pt', '.json'))
        weights, epoch, elapsed, args = snapshot_state(path)
        if epoch <= args['epochs_easy'] or epoch in seen:
            continue                      # the easy phase has not seen two-target takes
        seen.add(epoch)
        if not os.path.exists(cached):
            res = score(cases, people, weights, args['model'], tmp)
            with open(cached, 'w') as f:
                json.dump(res, f)
            print(f'{os.path.basename(path)}: score {res["score"]:.3f}', flush=True)
        with open(cached) as f:
            rows.append((os.path.basename(path), epoch, elapsed, json.load(f)))
    if os.path.exists(tmp):
        os.unlink(tmp)
    lines = ['| candidate | minutes | epochs | val HE | val VE | ' + ' | '.join(f'PE {p}' for p in people)
             + ' | tip jerk RMS (p99) | score |',
             '|---|---:|---:|---:|---:|' + '---:|' * len(people) + '---:|---:|']
    for label, epoch, elapsed, r in rows:
        lines.append(f'| {label} | {"" if elapsed is None else f"{elapsed / 60:.1f}"} | '
                     f'{"" if epoch is None else epoch} | {r["he"]:.2f} | {r["ve"]:.2f} | '
                     + ' | '.join(f'{r["pe"][p]:.2f}' for p in people)
                     + f' | {r["tip_jerk_rms"]:.1f} ({r["tip_jerk_p99"]:.1f}) | {r["score"]:.3f} |')
    text = '\n'.join(lines) + '\n'
    out = a.out or os.path.join(a.run, f'validation{tag}.md')
    with open(out + '.tmp', 'w') as f:
        f.write(text)
    os.replace(out + '.tmp', out)
    print(text)


if __name__ == '__main__':
    sys.exit(main())
