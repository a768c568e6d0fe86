"""Where the touching error lies: along the head-target ray (depth) or across it.

    touch_depth.py --weights LABEL=FILE [--weights ...] [--val ../../out/takes-val4/train] [--out FILE.md]

For each model (a .pt state dict or weights/*.json) and each validation
person (never the test people: this is for deciding what to train next) and
touching-target distance (horizontal, from the root, to 5 cm), the touching
error at the completion states (PyTorch rollout, as choose.py) split into its
signed component along the ray from the avatar's head to the target
(+ = beyond the target) and the rest, cm. Issue 16's notes: the error is
almost all depth, and its sign follows body size and target distance.
Per person also the depth slope: the along-ray error's least-squares slope on
the target distance, cm per 10 cm (0: the fingertip's depth follows the
target; -10: a fixed depth whatever the target's distance).
"""
import argparse
import collections
import os
import sys

import numpy as np
import torch

from choose import state_from_weights_json
from evaluate import completion_frames, glided, make_cases, torch_outputs
from features import tip_from_output

HERE = os.path.dirname(os.path.abspath(__file__))


def depth_split(tip, head, target):
    """(along, across) of tip - target, metres: along the unit ray head -> target
    (signed, + beyond the target) and the length of the rest."""
    d = np.asarray(tip, float) - np.asarray(target, float)
    ray = np.asarray(target, float) - np.asarray(head, float)
    ray = ray / np.linalg.norm(ray)
    along = float(d @ ray)
    return along, float(np.linalg.norm(d - along * ray))


def table(cases, outs):
    groups = collections.defaultdict(list)
    raw = collections.defaultdict(list)               # person -> (exact distance, along)
    for (person, take, av_t), y in zip(cases, outs):
        if not take.touching:
            continue
        for f in completion_frames(take):
            target = glided(av_t)[f]
            along, across = depth_split(tip_from_output(y[f]), y[f, 6:9], target)
            dist = float(np.hypot(target[0], target[2]))
            groups[(person, round(dist * 20) / 20)].append((along, across))
            raw[person].append((dist, along))
    rows = []
    for (person, dist), v in sorted(groups.items()):
        a = 100.0 * np.array(v)
        pe = np.hypot(a[:, 0], a[:, 1])
        rows.append(f'| {person} | {dist:.2f} | {len(a)} | {pe.mean():.1f} | {a[:, 0].mean():+.1f} | '
                    f'{np.sqrt((a[:, 0] ** 2).mean()):.1f} | {np.sqrt((a[:, 1] ** 2).mean()):.1f} |')
    return rows, slopes(raw)


def slopes(raw):
    """Per person: the least-squares slope of the along-ray error on the target's
    distance, cm per 10 cm (0: the depth follows the target; -10: a fixed depth
    whatever the target), and the along-ray error at the mean distance."""
    rows = []
    for person, v in sorted(raw.items()):
        d, e = np.array(v).T
        if len(d) < 2 or np.ptp(d) < 1e-6:
            continue
        k, c = np.polyfit(d, e, 1)
        rows.append(f'| {person} | {d.min():.2f}-{d.max():.2f} | {len(d)} | {10 * k:+.1f} | '
                    f'{100 * (c + k * d.mean()):+.1f} |')
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--weights', action='append', required=True, help='LABEL=FILE (.pt state dict or .json)')
    p.add_argument('--val', default=os.path.join(HERE, '..', '..', 'out', 'takes-val4', 'train'))
    p.add_argument('--out', help='write the tables here (markdown) as well')
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    cases = make_cases(a.val)
    lines = []
    for label, path in (w.split('=', 1) for w in a.weights):
        if path.endswith('.json'):
            tmp = os.path.join(os.path.dirname(os.path.abspath(a.out or path)), '.touch_depth.tmp.pt')
            torch.save(state_from_weights_json(path), tmp)
            outs = torch_outputs(tmp, 'moe', cases)
            os.unlink(tmp)
        else:
            outs = torch_outputs(path, 'moe', cases)
        rows, slope_rows = table(cases, outs)
        block = ['', f'{label}:', '',
                 '| person | target distance [m] | n | PE [cm] | mean along (+ beyond) | RMS along | RMS across |',
                 '|---|---:|---:|---:|---:|---:|---:|'] + rows + [
                 '', '| person | distances [m] | n | depth slope [cm per 10 cm] | along at mean distance [cm] |',
                 '|---|---|---:|---:|---:|'] + slope_rows
        print('\n'.join(block), flush=True)
        lines += block
    if a.out:
        with open(a.out + '.tmp', 'w') as f:
            f.write('\n'.join(lines) + '\n')
        os.replace(a.out + '.tmp', a.out)


if __name__ == '__main__':
    sys.exit(main())
