"""Turns a training checkpoint into model.pt + training.json, as train.py writes at the end.

    snapshot.py CHECKPOINT.pt OUT_DIR [--note TEXT]

For choosing among checkpoints of one run on validation takes (the training
person's held-out takes, never the test people); the averaged weights are
used when the run kept an average (--ema).
"""
import argparse
import glob
import json
import os
import sys

import torch

from model import count_parameters, make_model


def count_takes(folder):
    here = os.path.dirname(os.path.abspath(__file__))
    return len(glob.glob(os.path.join(here, folder, '**', '*.csv'), recursive=True))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('checkpoint')
    p.add_argument('out')
    p.add_argument('--note', default='')
    a = p.parse_args(argv)
    st = torch.load(a.checkpoint, map_location='cpu')
    args = st['args']
    weights = st['ema'] if st.get('ema') is not None else st['model']
    model = make_model(args['model'])
    model.load_state_dict(weights)
    os.makedirs(a.out, exist_ok=True)
    torch.save(weights, os.path.join(a.out, 'model.pt.tmp'))
    os.replace(os.path.join(a.out, 'model.pt.tmp'), os.path.join(a.out, 'model.pt'))
    last = st['history'][-1]
    summary = {'model': args['model'], 'parameters': count_parameters(model), 'args': args,
               'epochs_done': st['epoch'], 'stopped_by_budget': True,
               'train_seconds': round(st['elapsed'], 1),
               'final_losses': {k: last[k] for k in ('rec', 'gen', 'dis')},
               'torch': torch.__version__, 'takes': count_takes(args['takes']), 'snapshot_of': a.checkpoint, 'note': a.note,
               'switch_epoch': st.get('switch_epoch')}
    with open(os.path.join(a.out, 'training.json'), 'w') as f:
        json.dump(summary, f, indent=2)
    print(f"{a.out}: epoch {st['epoch']}, {st['elapsed'] / 60:.1f} min, rec {last['rec']:.4f}")


if __name__ == '__main__':
    sys.exit(main())
