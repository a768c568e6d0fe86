"""Ships a trained model: JSON and binary weights, the embedded header, provenance.

    ship.py TRAIN_OUT [--weights-dir weights]

Reads TRAIN_OUT/model.pt and TRAIN_OUT/training.json (written by train.py),
runs weights/export.py and weights/embed.py, and writes
deixis-default.provenance.json: how the model was made (command, seed, data,
duration, final losses).
"""
import argparse
import datetime
import hashlib
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
WEIGHTS = os.path.dirname(HERE)


OPTIONAL_FLAGS = [('input', 'angle'), ('tip_weight', 0.0), ('smooth_weight', 0.0), ('jerk_weight', 0.0),
                  ('velocity_weight', 0.0), ('closed_loop_prob', 0.0), ('closed_loop_start', 0),
                  ('closed_loop_ramp', 0), ('clip_frames', 30), ('long_clips_from', -1),
                  ('long_clips_after_min', -1.0), ('init', None), ('touch_share', -1.0), ('gating_lr_mult', 1.0),
                  ('no_touch_scaling', False), ('closed_loop_lr', -1.0),
                  ('snapshot_every_min', 0.0)]


def exact_args(info):
    """train.py's arguments that repeat the run epoch for epoch: the epochs done
    instead of the budget, the switch epoch instead of a switch by minutes."""
    args = dict(info['args'])
    if info['stopped_by_budget']:
        args.update(epochs_hard=max(info['epochs_done'] - args['epochs_easy'], 0), budget_min=1e9)
    if args.get('long_clips_after_min', -1.0) >= 0 and info.get('switch_epoch') is not None:
        args.update(long_clips_after_min=-1.0, long_clips_from=info['switch_epoch'])
    return args


def train_command(args):
    flags = ['--takes', args['takes'], '--out', args['out'], '--model', args['model'],
             '--seed', str(args['seed']), '--lr', repr(args['lr']), '--budget-min', repr(args['budget_min']),
             '--epochs-easy', str(args['epochs_easy']), '--epochs-hard', str(args['epochs_hard']),
             '--easy-pairs', str(args['easy_pairs']), '--hard-pairs', str(args['hard_pairs']),
             '--batch', str(args['batch']), '--threads', str(args['threads']),
             '--optimizer', args.get('optimizer', 'sgd'), '--ema', repr(args.get('ema', 0.0))]
    # Options added later (issue 16), written only when they are not the default,
    # so the commands of earlier models read as before.
    for key, default in OPTIONAL_FLAGS:
        value = args.get(key, default)
        if value != default and value is not None:
            flag = '--' + key.replace('_', '-')
            flags += [flag] if value is True else [flag, value if isinstance(value, str) else repr(value)]
    return 'cd weights/training && /usr/bin/python3 train.py ' + ' '.join(flags)


def run(cmd):
    print('+', ' '.join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('train_out')
    p.add_argument('--weights-dir', default=WEIGHTS)
    p.add_argument('--data-seed', type=int, default=1, help='seed given to generator.py')
    p.add_argument('--data-out', default='../../out/takes', help='folder generator.py wrote the takes to')
    p.add_argument('--data-flags', default='', help="generator.py's further flags (e.g. --train-heights ...)")
    p.add_argument('--data-what', default='generated takes of the 170 cm training person (generator.py, '
                   'TRAINING_STYLE): single-target grids twice, every ordered two-target pair once',
                   help='what the training takes are, for the provenance')
    a = p.parse_args(argv)
    with open(os.path.join(a.train_out, 'training.json')) as f:
        info = json.load(f)
    if info['model'] != 'moe':
        raise SystemExit(f"{a.train_out} holds a {info['model']} model; only the MoE model ships")
    base = os.path.join(a.weights_dir, 'deixis-default')
    about = (f"deixis default model: trained by weights/training/train.py on generated takes "
             f"(seed {info['args']['seed']}), {info['epochs_done']} epochs, "
             f"{info['train_seconds'] / 60:.1f} min")
    run([sys.executable, os.path.join(WEIGHTS, 'export.py'), os.path.join(a.train_out, 'model.pt'),
         '--json', base + '.json', '--bin', base + '.bin', '--handedness', 'right', '--about', about])
    run([sys.executable, os.path.join(WEIGHTS, 'embed.py'), base + '.bin',
         os.path.join(a.weights_dir, 'default_weights_data.hpp')])
    with open(base + '.bin', 'rb') as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    further = train_command(info['args']).split(' --ema ', 1)[1].split(' ', 1)[1:]
    prov = {
        'model': 'deixis-default (right-handed)',
        'made': datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ'),
        'data': {
            'command': (f'cd weights/training && /usr/bin/python3 generator.py --out {a.data_out} --seed {a.data_seed}'
                        + (' ' + a.data_flags if a.data_flags else '')),
            'seed': a.data_seed,
            'takes': info['takes'],
            'what': a.data_what,
        },
        'training': {
            'command': train_command(info['args']),
            'seed': info['args']['seed'],
            'epochs_done': info['epochs_done'],
            'epochs_easy': info['args']['epochs_easy'],
            'stopped_by_budget': info['stopped_by_budget'],
            'reproduce_exactly': train_command(exact_args(info)),
            'train_seconds': info['train_seconds'],
            'final_losses': info['final_losses'],
            'recipe': 'paper section 4.3: curriculum, L1 over 10 teacher-forced output frames, '
                      'LSGAN short (k=2) + long (k=10) discriminators at 0.5, SGD momentum 0.8, '
                      'batch 32, lr decay 0.999 per epoch',
            'deviation': (f"initial learning rate {info['args']['lr']:g} instead of the paper's 1e-3 "
                          '(1e-3 does not converge within the time budget; see weights/README.md)'
                          + (f"; the shipped weights are the exponential moving average (decay "
                             f"{info['args']['ema']:g} per batch) of the SGD iterates"
                             if info['args'].get('ema', 0) > 0 else '')
                          + (f"; further options, off in the paper's recipe: {' '.join(further)} "
                             '(weights/training/notes/issue16.md)' if further else '')),
            'torch': info['torch'],
            'threads': info['args']['threads'],
        },
        'export': {
            'json': os.path.basename(base + '.json'),
            'bin': os.path.basename(base + '.bin'),
            'bin_sha256': digest,
            'header': 'default_weights_data.hpp (weights/embed.py of the .bin)',
        },
    }
    if info.get('snapshot_of'):
        prov['training']['chosen'] = (
            f"checkpoint after epoch {info['epochs_done']} ({info['train_seconds'] / 60:.1f} min) of the run "
            f"above (budget {info['args']['budget_min']:g} min), chosen on validation takes (generator.py "
            "--seed 2, choose.py), score HE/3 + VE/4 + PE/6; never on the test people. "
            + info.get('note', ''))
        prov['training']['stopped_by_budget'] = False
    tmp = base + '.provenance.json.tmp'
    with open(tmp, 'w') as f:
        json.dump(prov, f, indent=2)
        f.write('\n')
    os.replace(tmp, base + '.provenance.json')
    print(f'wrote {base}.json, .bin, .provenance.json and default_weights_data.hpp')


if __name__ == '__main__':
    sys.exit(main())
