"""Trains the retargeting network with the paper's recipe under a time budget.

Section 4.3: curriculum from single-target to two-target clips (two-target
pairs resampled every epoch), L1 reconstruction over the 10 output frames of
each 30-frame clip with teacher-forced avatar windows (the 10 windows go
through the network as one batch), LSGAN with a short (kernel 2) and a long
(kernel 10) discriminator at weight 0.5, SGD momentum 0.8, batch 32,
learning rate lr0 * 0.999^epoch.

Deterministic for a seed: the data of epoch e depends only on (seed, e), torch
runs with a fixed thread count, and checkpoints carry every state, so a
resumed run gives the same model as an uninterrupted one.
"""
import argparse
import copy
import glob
import json
import os
import sys
import time

import numpy as np
import torch

from discriminators import TemporalDiscriminator, lsgan_discriminator_loss, lsgan_generator_loss
from model import count_parameters, make_model
from pairing import CLIP_LENGTH, WINDOW, build_clips, sample_pairs
from takes import read_take
from torch_geometry import POSITION_COLUMNS, ROTATION_COLUMNS, avatar_row_from_output_t, tip_from_output_t

OUTPUT_FRAMES = 10
ADV_WEIGHT = 0.5
LR_DECAY = 0.999


def load_takes(folder):
    files = sorted(glob.glob(os.path.join(folder, '**', '*.csv'), recursive=True))
    if not files:
        raise SystemExit(f'no takes (*.csv) under {folder}; run generator.py first')
    return [read_take(f) for f in files]


def windows(user, avatar):
    """Clips [B, 30, 16] -> the 10 teacher-forced window pairs [B*10, 20, 16]
    (a clip of T frames: its T - 20 output frames).

    Output frame t = 20..29: user rows t-19..t, avatar rows t-20..t-1.
    """
    n_out = user.shape[1] - WINDOW
    u = user.unfold(1, WINDOW, 1)[:, 1:1 + n_out]      # [B, 10, 16, 20]
    a = avatar.unfold(1, WINDOW, 1)[:, 0:n_out]
    flat = lambda w: w.permute(0, 1, 3, 2).reshape(-1, WINDOW, w.shape[2])
    return flat(u), flat(a)


def rollout_outputs(model, user, avatar, targets, pos_scale, feed_prob, generator=None):
    """The 10 outputs of each clip with the avatar's own outputs fed back (scheduled sampling).

    user, avatar [B, 30, 16], targets [B, 30, 3] (the avatar's), pos_scale [B]
    (pairing.pair_clips). Output frame 20 + k sees avatar rows k..k+19; each row
    20..28 is, with probability feed_prob (drawn per clip and frame), the row
    computed from the network's output for that frame (as the engine's
    autoregressive loop does), else the true one. The gradient flows through the
    fed-back rows (training through the loop). feed_prob 0 is the
    teacher-forced batch of windows() exactly; otherwise the 10 frames run one
    after another, each a forward of the B clips.
    """
    n_out = user.shape[1] - WINDOW            # 10 for the paper's 30-frame clips
    if feed_prob <= 0.0:
        uw, aw = windows(user, avatar)
        return model(uw, aw).reshape(user.shape[0], n_out, -1)
    b = user.shape[0]
    feed = torch.rand(b, n_out - 1, generator=generator) < feed_prob
    rows = list(avatar.unbind(1))
    outs = []
    for k in range(n_out):
        y_k = model(user[:, k + 1:k + 1 + WINDOW], torch.stack(rows[k:k + WINDOW], dim=1))
        outs.append(y_k)
        if k < n_out - 1:
            t = WINDOW + k
            own = avatar_row_from_output_t(y_k, targets[:, t], pos_scale, avatar[:, t, 12:16])
            rows[t] = torch.where(feed[:, k:k + 1], own.to(avatar.dtype), avatar[:, t])
    return torch.stack(outs, dim=1)


def feed_probability(args, epoch, switch_epoch=None):
    """Closed-loop feed-back probability: 0 before --closed-loop-start (or, with a
    two-phase schedule, before the switch epoch, which then replaces it), then a
    linear ramp over --closed-loop-ramp epochs up to --closed-loop-prob."""
    p_max = getattr(args, 'closed_loop_prob', 0.0)
    if p_max <= 0.0:
        return 0.0
    start, ramp = getattr(args, 'closed_loop_start', 0), getattr(args, 'closed_loop_ramp', 0)
    if two_phase(args):
        if switch_epoch is None or epoch < switch_epoch:
            return 0.0
        start = switch_epoch
    if epoch < start:
        return 0.0
    return p_max if ramp <= 0 else p_max * min(1.0, (epoch - start + 1) / ramp)


def two_phase(args):
    """--long-clips-from / --long-clips-after-min: teacher-forced 30-frame clips first
    (cheap epochs), then --clip-frames clips with the closed loop."""
    return (getattr(args, 'long_clips_from', -1) >= 0
            or getattr(args, 'long_clips_after_min', -1.0) >= 0)


def switch_epoch_now(args, epoch, elapsed_s, known):
    """The two-phase schedule's switch epoch once it is known, else None: a fixed
    --long-clips-from, or the first epoch that starts with --long-clips-after-min
    minutes used (decided at run time, kept in the checkpoint)."""
    if known is not None:
        return known
    if getattr(args, 'long_clips_from', -1) >= 0:
        return args.long_clips_from
    if getattr(args, 'long_clips_after_min', -1.0) >= 0 and elapsed_s >= 60.0 * args.long_clips_after_min:
        return epoch
    return None


def closed_loop_start(args, switch_epoch=None):
    """The first epoch of the closed loop (the switch epoch of a two-phase schedule,
    else --closed-loop-start), or None while it is not known or there is none."""
    if getattr(args, 'closed_loop_prob', 0.0) <= 0.0:
        return None
    if two_phase(args):
        return switch_epoch
    return getattr(args, 'closed_loop_start', 0)


def scheduled_lr(args, epoch, switch_epoch=None):
    """--lr decaying by LR_DECAY an epoch; with --closed-loop-lr, at most that from
    the closed loop's first epoch on (issue 16: run F's closed loop diverged at 0.016)."""
    lr = args.lr * LR_DECAY ** epoch
    cap = getattr(args, 'closed_loop_lr', -1.0)
    start = closed_loop_start(args, switch_epoch)
    if cap > 0 and start is not None and epoch >= start:
        lr = min(lr, cap)
    return lr


def reconstruction_loss(y_hat, y):
    """Eq. 5: L1 norm over the 21 numbers, averaged over the 10 frames and the batch."""
    return (y_hat - y).abs().sum(-1).mean()


def tip_loss(y_hat, y):
    """L1 of the fingertip in the root frame (R_hand * tip_hand + hand), metres.

    Eq. 5 weighs the fingertip only through its hand-frame offset; the avatar's
    touching error is the root-frame point, where a hand-rotation error moves
    the tip by 16 cm x the angle.
    """
    return (tip_from_output_t(y_hat) - tip_from_output_t(y)).abs().sum(-1).mean()


def motion_tracks(y):
    """[B, T, 21] -> [B, T, 24]: head and hand positions, 6D rotations, root-frame tip."""
    return torch.cat([y[..., POSITION_COLUMNS], y[..., ROTATION_COLUMNS], tip_from_output_t(y)], dim=-1)


def smoothness_loss(y_hat, y):
    """L1 between the second and third frame differences of predicted and true motion.

    The 10 teacher-forced outputs are preceded by 3 true frames, so the first
    differences straddle the seam; a network whose output jumps as the window
    slides by one frame pays here (the avatar's jitter), not in eq. 5.
    """
    past = y[:, WINDOW - 3:WINDOW]
    fake = motion_tracks(torch.cat([past, y_hat], dim=1))
    real = motion_tracks(y[:, WINDOW - 3:])
    loss = 0.0
    for order in (2, 3):
        df, dr = torch.diff(fake, n=order, dim=1), torch.diff(real, n=order, dim=1)
        loss = loss + (df - dr).abs().sum(-1).mean()
    return loss


def _position_tracks(y):
    return torch.cat([y[..., 6:9], y[..., 15:18], tip_from_output_t(y)], dim=-1)


def difference_loss(y_hat, y_out, order):
    """L1 between predicted and true frame differences of the given order of the head,
    wrist and root-frame fingertip positions over the output frames themselves (no
    seam with the true past: a constant offset costs nothing, only the motion's shape
    does), metres per frame^order."""
    d = lambda z: torch.diff(_position_tracks(z), n=order, dim=1)
    return (d(y_hat) - d(y_out)).abs().sum(-1).mean()


def jerk_loss(y_hat, y_out):
    """Third differences: frame-to-frame jitter."""
    return difference_loss(y_hat, y_out, 3)


def velocity_loss(y_hat, y_out):
    """First differences: a late start and a catching-up burst both cost here."""
    return difference_loss(y_hat, y_out, 1)


class Trainer:
    def __init__(self, args):
        self.args = args
        torch.manual_seed(args.seed)
        self.model = make_model(args.model, getattr(args, 'input', 'angle'))
        self.d_short = TemporalDiscriminator(kernel=2)
        self.d_long = TemporalDiscriminator(kernel=10)
        if args.optimizer == 'sgd':
            opt = lambda params: torch.optim.SGD(params, lr=args.lr, momentum=0.8)
        else:
            opt = lambda params: torch.optim.Adam(params, lr=args.lr)
        # --gating-lr-mult: the gating GRU, the only way the target distance reaches
        # the output (issue 16), may learn faster than the rest.
        mult = getattr(args, 'gating_lr_mult', 1.0)
        gating = [p for n, p in self.model.named_parameters() if n.startswith('gating_network.')]
        rest = [p for n, p in self.model.named_parameters() if not n.startswith('gating_network.')]
        self.opt_g = opt(self.model.parameters()) if mult == 1.0 or not gating else \
            opt([{'params': rest}, {'params': gating, 'lr': args.lr * mult, 'lr_mult': mult}])
        self.opt_d = opt(list(self.d_short.parameters()) + list(self.d_long.parameters()))
        # Polyak-style exponential average of the weights (and BN statistics):
        # the exported model, steadier than the last SGD iterate.
        self.ema = copy.deepcopy(self.model) if args.ema > 0 else None
        self.epoch = 0
        self.elapsed = 0.0
        self.switch_epoch = None   # two-phase schedule: first epoch of long closed-loop clips
        self.history = []

    @torch.no_grad()
    def update_ema(self):
        d = self.args.ema
        for e, p in zip(self.ema.state_dict().values(), self.model.state_dict().values()):
            if e.dtype.is_floating_point:
                e.mul_(d).add_(p, alpha=1.0 - d)
            else:
                e.copy_(p)

    def state(self):
        return {'model': self.model.state_dict(), 'd_short': self.d_short.state_dict(),
                'd_long': self.d_long.state_dict(), 'opt_g': self.opt_g.state_dict(),
                'opt_d': self.opt_d.state_dict(), 'epoch': self.epoch,
                'elapsed': self.elapsed, 'history': self.history, 'args': vars(self.args),
                'switch_epoch': self.switch_epoch,
                'ema': self.ema.state_dict() if self.ema is not None else None}

    def load(self, st):
        self.model.load_state_dict(st['model'])
        self.d_short.load_state_dict(st['d_short'])
        self.d_long.load_state_dict(st['d_long'])
        self.opt_g.load_state_dict(st['opt_g'])
        self.opt_d.load_state_dict(st['opt_d'])
        self.epoch, self.elapsed, self.history = st['epoch'], st['elapsed'], st['history']
        self.switch_epoch = st.get('switch_epoch')
        if self.ema is not None and st.get('ema') is not None:
            self.ema.load_state_dict(st['ema'])

    def set_lr(self):
        lr = scheduled_lr(self.args, self.epoch, self.switch_epoch)
        for opt in (self.opt_g, self.opt_d):
            for g in opt.param_groups:
                g['lr'] = lr * g.get('lr_mult', 1.0)
        return lr

    def step(self, user, avatar, y, targets=None, pos_scale=None, feed_prob=0.0, generator=None):
        y_hat = rollout_outputs(self.model, user, avatar, targets, pos_scale, feed_prob, generator)
        y_out = y[:, WINDOW:]
        rec = reconstruction_loss(y_hat, y_out)
        extra = 0.0
        if getattr(self.args, 'tip_weight', 0.0) > 0:
            extra = extra + self.args.tip_weight * tip_loss(y_hat, y_out)
        if getattr(self.args, 'smooth_weight', 0.0) > 0:
            extra = extra + self.args.smooth_weight * smoothness_loss(y_hat, y)
        if getattr(self.args, 'jerk_weight', 0.0) > 0:
            extra = extra + self.args.jerk_weight * jerk_loss(y_hat, y_out)
        if getattr(self.args, 'velocity_weight', 0.0) > 0:
            extra = extra + self.args.velocity_weight * velocity_loss(y_hat, y_out)
        past = y[:, WINDOW - OUTPUT_FRAMES:WINDOW]
        real = y[:, WINDOW - OUTPUT_FRAMES:]
        fake = torch.cat([past, y_hat], dim=1)
        gen = lsgan_generator_loss(self.d_short, fake) + lsgan_generator_loss(self.d_long, fake)
        self.opt_g.zero_grad(set_to_none=True)
        (rec + extra + ADV_WEIGHT * gen).backward()
        self.opt_g.step()
        fake = fake.detach()
        dis = ADV_WEIGHT * (lsgan_discriminator_loss(self.d_short, real, fake)
                            + lsgan_discriminator_loss(self.d_long, real, fake))
        self.opt_d.zero_grad(set_to_none=True)
        dis.backward()
        self.opt_d.step()
        if self.ema is not None:
            self.update_ema()
        return rec.item(), gen.item(), dis.item()


def epoch_data(args, easy_takes, hard_takes, easy_clips, epoch, length=None):
    """The epoch's clips (length frames, --clip-frames by default), shuffled: (user,
    avatar, outputs) and, when easy_clips has them, the avatar's targets and output
    scales (pairing.build_clips with_targets)."""
    rng = np.random.default_rng([args.seed, epoch])
    with_targets = len(easy_clips) == 5
    if epoch < args.epochs_easy:
        parts = easy_clips
    else:
        share = getattr(args, 'touch_share', -1.0)
        hard = build_clips(hard_takes, sample_pairs(hard_takes, rng, args.hard_pairs, share if share >= 0 else None), rng,
                           args.input, with_targets, length or getattr(args, 'clip_frames', CLIP_LENGTH),
                           not getattr(args, 'no_touch_scaling', False))
        # Single-target clips stay in the mix so the easy task is not forgotten.
        keep = rng.permutation(len(easy_clips[0]))[:len(hard[0]) // 2]
        parts = [np.concatenate([h, e[keep]]) for h, e in zip(hard, easy_clips)]
    order = rng.permutation(len(parts[0]))
    return tuple(torch.from_numpy(p[order]) for p in parts)


def save_atomic(obj, path):
    tmp = path + '.tmp'
    torch.save(obj, tmp)
    os.replace(tmp, path)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--takes', required=True, help='folder of the training person\'s takes')
    p.add_argument('--out', required=True, help='folder for checkpoint.pt, model.pt, training.json')
    p.add_argument('--model', choices=['moe', 'mlp'], default='moe')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--epochs-easy', type=int, default=10)
    p.add_argument('--epochs-hard', type=int, default=200)
    p.add_argument('--easy-pairs', type=int, default=600, help='single-target pairs (fixed set)')
    p.add_argument('--hard-pairs', type=int, default=60, help='two-target pairs drawn per epoch')
    p.add_argument('--batch', type=int, default=32)
    p.add_argument('--ema', type=float, default=0.0,
                   help='if > 0, model.pt is the exponential moving average of the weights with this decay per batch')
    p.add_argument('--lr', type=float, default=1e-3)
    p.add_argument('--optimizer', choices=['sgd', 'adam'], default='sgd',
                   help="sgd: the paper's (momentum 0.8); adam: a documented deviation")
    p.add_argument('--budget-min', type=float, default=60.0, help='stop after this many minutes')
    p.add_argument('--threads', type=int, default=1)
    p.add_argument('--resume', action='store_true', help='continue from OUT/checkpoint.pt')
    p.add_argument('--input', choices=['angle', 'posrot'], default='angle',
                   help="angle: the paper's features; posrot: section 5.1.1's position-rotation ablation")
    p.add_argument('--tip-weight', type=float, default=0.0,
                   help='weight of the L1 loss on the root-frame fingertip (metres); 0: eq. 5 only')
    p.add_argument('--smooth-weight', type=float, default=0.0,
                   help='weight of the L1 loss on the 2nd and 3rd frame differences of the output motion')
    p.add_argument('--jerk-weight', type=float, default=0.0,
                   help='weight of the L1 loss on the third differences of head, wrist and fingertip '
                        'positions within the 10 output frames (rolled out with --closed-loop-prob)')
    p.add_argument('--velocity-weight', type=float, default=0.0,
                   help='weight of the L1 loss on the first differences of head, wrist and fingertip '
                        'positions within the 10 output frames')
    p.add_argument('--closed-loop-prob', type=float, default=0.0,
                   help='if > 0, the avatar rows of the 10 output frames are fed back from the network\'s '
                        'own outputs with up to this probability (scheduled sampling; all losses then see '
                        'the rolled-out outputs)')
    p.add_argument('--closed-loop-start', type=int, default=0, help='first epoch with feed-back')
    p.add_argument('--closed-loop-ramp', type=int, default=0,
                   help='epochs over which the feed-back probability rises linearly to --closed-loop-prob')
    p.add_argument('--clip-frames', type=int, default=CLIP_LENGTH,
                   help='frames per training clip (30: the paper\'s, 10 output frames); longer clips '
                        'give --closed-loop-prob rollouts of clip-frames - 20 frames')
    p.add_argument('--long-clips-from', type=int, default=-1,
                   help='two-phase schedule: epochs before this one train teacher-forced on 30-frame clips, '
                        'from it on --clip-frames clips with the closed loop ramping from it (replaces '
                        '--closed-loop-start); -1: off')
    p.add_argument('--long-clips-after-min', type=float, default=-1.0,
                   help='the same, switching at the first epoch that starts with this many training minutes '
                        'used (the epoch is recorded as switch_epoch; --long-clips-from it repeats the run)')
    p.add_argument('--init', help='start from this state dict (official tensor names, e.g. a shipped '
                                  'model.pt); the discriminators and optimisers start fresh')
    p.add_argument('--touch-share', type=float, default=-1.0,
                   help='if in 0..1, the share of touching pairs among the two-target clips (default: '
                        'categories equally likely)')
    p.add_argument('--no-touch-scaling', action='store_true',
                   help='no 0.9/1/1.1 scaling of touching takes (section 3.3; issue 16: it scales the target '
                        'distance with the scale input)')
    p.add_argument('--gating-lr-mult', type=float, default=1.0,
                   help="the gating network's learning rate over the rest's (issue 16)")
    p.add_argument('--closed-loop-lr', type=float, default=-1.0,
                   help='if > 0, the learning rate is at most this from the closed loop\'s first epoch on '
                        '(the switch epoch of a two-phase schedule)')
    p.add_argument('--snapshot-every-min', type=float, default=0.0,
                   help='if > 0, copy the checkpoint to OUT/snapshots/ every this many training minutes')
    args = p.parse_args(argv)
    if args.long_clips_from >= 0 and args.long_clips_after_min >= 0:
        p.error('--long-clips-from and --long-clips-after-min: give one of them')
    if two_phase(args) and args.closed_loop_prob <= 0:
        p.error('--long-clips-from / --long-clips-after-min need --closed-loop-prob > 0')
    if args.touch_share > 1.0:
        p.error('--touch-share: a share, 0..1 (negative: off)')
    if args.gating_lr_mult <= 0:
        p.error('--gating-lr-mult must be > 0')
    if args.clip_frames <= WINDOW:
        p.error(f'--clip-frames {args.clip_frames}: a clip needs more than the window\'s {WINDOW} frames '
                '(its output frames are the rest)')
    torch.set_num_threads(args.threads)
    os.makedirs(args.out, exist_ok=True)
    ckpt_path = os.path.join(args.out, 'checkpoint.pt')

    t_load = time.time()
    takes = load_takes(args.takes)
    easy_takes = [t for t in takes if not t.two_targets]
    hard_takes = [t for t in takes if t.two_targets]
    rng0 = np.random.default_rng([args.seed, 424242])
    closed_loop = args.closed_loop_prob > 0
    if closed_loop and (args.input != 'angle' or args.model != 'moe'):
        raise SystemExit('--closed-loop-prob needs --model moe --input angle (the avatar row from the output)')
    easy_clips = build_clips(easy_takes, sample_pairs(easy_takes, rng0, args.easy_pairs), rng0, args.input,
                             with_targets=closed_loop, length=args.clip_frames,
                             touch_scales=not args.no_touch_scaling)
    # Two-phase schedule: the single-target clips at both lengths (the same pairs).
    easy_short = None
    if two_phase(args):
        rng0 = np.random.default_rng([args.seed, 424242])
        easy_short = build_clips(easy_takes, sample_pairs(easy_takes, rng0, args.easy_pairs), rng0, args.input,
                                 with_targets=True, length=CLIP_LENGTH, touch_scales=not args.no_touch_scaling)
    print(f'{len(takes)} takes, {len(easy_clips[0])} single-target clips '
          f'({time.time() - t_load:.1f} s)', flush=True)

    tr = Trainer(args)
    if args.init and not (args.resume and os.path.exists(ckpt_path)):
        init = torch.load(args.init, map_location='cpu')
        tr.model.load_state_dict(init)
        if tr.ema is not None:
            tr.ema.load_state_dict(init)
        print(f'initialised from {args.init}', flush=True)
    if args.resume and os.path.exists(ckpt_path):
        tr.load(torch.load(ckpt_path))
        print(f'resumed at epoch {tr.epoch} ({tr.elapsed / 60:.1f} min used)', flush=True)
    print(f'{args.model}: {count_parameters(tr.model)} parameters', flush=True)
    total_epochs = args.epochs_easy + args.epochs_hard
    budget = args.budget_min * 60.0
    stopped_by_budget = False
    while tr.epoch < total_epochs:
        if tr.elapsed >= budget:
            stopped_by_budget = True
            break
        t0 = time.time()
        tr.switch_epoch = switch_epoch_now(args, tr.epoch, tr.elapsed, tr.switch_epoch)
        lr = tr.set_lr()
        if easy_short is not None and (tr.switch_epoch is None or tr.epoch < tr.switch_epoch):
            data = epoch_data(args, easy_takes, hard_takes, easy_short, tr.epoch, CLIP_LENGTH)
        else:
            data = epoch_data(args, easy_takes, hard_takes, easy_clips, tr.epoch)
        feed = feed_probability(args, tr.epoch, tr.switch_epoch)
        # The feed-back draws of epoch e depend only on (seed, e), as the data do.
        feed_rng = torch.Generator().manual_seed(args.seed * 1000003 + tr.epoch)
        tr.model.train()
        sums = np.zeros(3)
        n = 0
        for b in range(0, len(data[0]) - args.batch + 1, args.batch):
            batch = [d[b:b + args.batch] for d in data]
            if closed_loop:
                sums += tr.step(*batch, feed_prob=feed, generator=feed_rng)
            else:
                sums += tr.step(*batch)
            n += 1
        before = tr.elapsed
        tr.elapsed += time.time() - t0
        rec, gen, dis = sums / max(n, 1)
        if not np.isfinite(sums).all():
            # Diverged (issue 16's run H: the closed loop at lr 0.008): stop before the
            # checkpoint is overwritten, so it and the snapshots keep the last finite epoch.
            sys.exit(f'train.py: epoch {tr.epoch + 1}: a loss is not finite (rec {rec:.4g}, gen {gen:.4g}, '
                     f'dis {dis:.4g}); {args.out}/checkpoint.pt stays at epoch {tr.epoch} '
                     '(try a lower --lr or --closed-loop-lr)')
        phase = 'easy' if tr.epoch < args.epochs_easy else 'hard'
        tr.history.append({'epoch': tr.epoch, 'phase': phase, 'lr': lr, 'batches': n, 'feed_prob': feed,
                           'clip_frames': int(data[0].shape[1]),
                           'rec': rec, 'gen': gen, 'dis': dis, 'elapsed_s': tr.elapsed})
        tr.epoch += 1
        per_epoch = tr.elapsed / max(len(tr.history), 1)
        left = min(budget - tr.elapsed, per_epoch * (total_epochs - tr.epoch))
        print(f'epoch {tr.epoch}/{total_epochs} [{phase}] rec {rec:.4f} gen {gen:.4f} '
              f'dis {dis:.4f} lr {lr:.2e} feed {feed:.2f} | {tr.elapsed / 60:.1f} min, ~{max(left, 0) / 60:.1f} min left',
              flush=True)
        save_atomic(tr.state(), ckpt_path)
        period = 60.0 * args.snapshot_every_min
        if period > 0 and int(tr.elapsed / period) > int(before / period):
            os.makedirs(os.path.join(args.out, 'snapshots'), exist_ok=True)
            save_atomic(tr.state(), os.path.join(args.out, 'snapshots', f'epoch-{tr.epoch:05d}.pt'))

    save_atomic(tr.model.state_dict(), os.path.join(args.out, 'model_last_iterate.pt'))
    final = tr.ema if tr.ema is not None else tr.model
    save_atomic(final.state_dict(), os.path.join(args.out, 'model.pt'))
    last = tr.history[-1] if tr.history else {}
    summary = {'model': args.model, 'parameters': count_parameters(tr.model),
               'args': vars(args), 'epochs_done': tr.epoch, 'stopped_by_budget': stopped_by_budget,
               'train_seconds': round(tr.elapsed, 1), 'switch_epoch': tr.switch_epoch,
               'final_losses': {k: last.get(k) for k in ('rec', 'gen', 'dis')},
               'torch': torch.__version__, 'takes': len(takes)}
    tmp = os.path.join(args.out, 'training.json.tmp')
    with open(tmp, 'w') as f:
        json.dump(summary, f, indent=2)
    os.replace(tmp, os.path.join(args.out, 'training.json'))
    print(json.dumps(summary['final_losses']), f'{tr.elapsed / 60:.1f} min', flush=True)


if __name__ == '__main__':
    sys.exit(main())
