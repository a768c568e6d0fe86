import argparse
import contextlib
import glob
import io
import os
import tempfile
import unittest

import numpy as np
import torch

from tests import helpers  # noqa: F401
import generator as g
import train
from body import Body
from features import tip_from_output
from takes import write_take
from torch_geometry import tip_from_output_t


def args(**kw):
    base = dict(model='moe', seed=3, lr=3e-2, optimizer='sgd', ema=0.0)
    base.update(kw)
    return argparse.Namespace(**base)


def tiny_touch_takes(folder):
    """Four touching takes (one and two targets, 1.45 and 1.95 m) in FOLDER/takes,
    for the tiny training runs; returns that folder."""
    takes_dir = os.path.join(folder, 'takes')
    os.makedirs(takes_dir)
    grid, two = g.single_targets(True), g.two_target_grid(True)
    for k, (h, cat, tg) in enumerate([(1.45, 'touch_one', [grid[0]]), (1.95, 'touch_one', [grid[5]]),
                                      (1.45, 'touch_two', [two[0], two[4]]), (1.95, 'touch_two', [two[2], two[9]])]):
        write_take(g.generate_take(Body(h), g.TRAINING_STYLE, cat, tg, np.random.default_rng(k)),
                   os.path.join(takes_dir, f'{k}.csv'))
    return takes_dir


class Windows(unittest.TestCase):
    def test_teacher_forced_windows(self):
        # Row value = frame index, so each window shows which frames it holds.
        frames = torch.arange(30.0).reshape(1, 30, 1).repeat(2, 1, 16)
        uw, aw = train.windows(frames, frames + 100)
        self.assertEqual(tuple(uw.shape), (20, 20, 16))
        for k in range(10):
            t = 20 + k
            self.assertEqual(uw[k, :, 0].tolist(), [float(f) for f in range(t - 19, t + 1)])
            self.assertEqual(aw[k, :, 0].tolist(), [100.0 + f for f in range(t - 20, t)])
        self.assertTrue(torch.equal(uw[10:], uw[:10]))   # second clip, same layout


class Determinism(unittest.TestCase):
    def run_steps(self, a):
        g = torch.Generator().manual_seed(0)
        u, av = torch.randn(32, 30, 16, generator=g), torch.randn(32, 30, 16, generator=g)
        y = torch.randn(32, 30, 21, generator=g)
        tr = train.Trainer(a)
        losses = [tr.step(u, av, y) for _ in range(2)]
        return losses, tr

    def test_same_seed_same_model(self):
        torch.set_num_threads(1)
        l1, t1 = self.run_steps(args())
        l2, t2 = self.run_steps(args())
        self.assertEqual(l1, l2)
        for a, b in zip(t1.model.state_dict().values(), t2.model.state_dict().values()):
            self.assertTrue(torch.equal(a, b))
        _, t3 = self.run_steps(args(seed=4))
        self.assertFalse(torch.equal(t1.model.gru.weight_hh_l0, t3.model.gru.weight_hh_l0))

    def test_training_reduces_the_loss(self):
        torch.set_num_threads(1)
        g = torch.Generator().manual_seed(1)
        u, av = torch.randn(32, 30, 16, generator=g), torch.randn(32, 30, 16, generator=g)
        y = torch.randn(32, 30, 21, generator=g) * 0.1
        tr = train.Trainer(args())
        first = tr.step(u, av, y)[0]
        for _ in range(30):
            last = tr.step(u, av, y)[0]
        self.assertLess(last, 0.8 * first)

    def test_resume_restores_every_state(self):
        torch.set_num_threads(1)
        a = args(ema=0.9)
        _, t1 = self.run_steps(a)
        t2 = train.Trainer(a)
        t2.load(t1.state())
        g = torch.Generator().manual_seed(9)
        batch = (torch.randn(32, 30, 16, generator=g), torch.randn(32, 30, 16, generator=g),
                 torch.randn(32, 30, 21, generator=g))
        self.assertEqual(t1.step(*batch), t2.step(*batch))
        self.assertTrue(torch.equal(t1.ema.gru.weight_ih_l0, t2.ema.gru.weight_ih_l0))


class ExtraLosses(unittest.TestCase):
    def outputs(self, seed=0):
        take = g.generate_take(Body(1.70), g.TRAINING_STYLE, 'touch_one', [g.single_targets(True)[3]],
                               np.random.default_rng(seed))
        from pairing import take_outputs
        y = take_outputs(take)[:60]
        return torch.from_numpy(np.stack([y[0:30], y[30:60]]).astype(np.float64))

    def test_tip_in_torch_equals_numpy(self):
        y = self.outputs()
        np.testing.assert_allclose(tip_from_output_t(y).numpy(), tip_from_output(y.numpy()), atol=1e-12)

    def test_tip_loss_is_the_root_frame_distance(self):
        y = self.outputs()[:, 20:30]
        self.assertEqual(train.tip_loss(y, y).item(), 0.0)
        moved = y.clone()
        moved[..., 15] += 0.02            # hand 2 cm along x: the tip moves with it
        self.assertAlmostEqual(train.tip_loss(moved, y).item(), 0.02, places=9)
        turned = y.clone()
        turned[..., 18:21] *= 1.5         # longer finger: the tip moves by half its offset
        want = 0.5 * np.abs(tip_from_output(y.numpy()) - y[..., 15:18].numpy()).sum(-1).mean()
        self.assertAlmostEqual(train.tip_loss(turned, y).item(), want, places=9)

    def test_smoothness_loss_sees_jitter_not_truth(self):
        y = self.outputs()
        self.assertEqual(train.smoothness_loss(y[:, 20:30], y).item(), 0.0)
        g0 = torch.Generator().manual_seed(2)
        noisy = y[:, 20:30] + 0.003 * torch.randn(y[:, 20:30].shape, generator=g0, dtype=y.dtype)
        # Same mean error, once as a constant offset and once as frame-to-frame noise.
        offset = y[:, 20:30] + 0.003 * (2.0 / np.pi) ** 0.5
        self.assertGreater(train.smoothness_loss(noisy, y).item(), 3 * train.smoothness_loss(offset, y).item())
        self.assertGreater(train.smoothness_loss(offset, y).item(), 0.0)   # the seam with the past frames



def paired_clips(heights=(1.45, 1.95), seed=0, length=30):
    """Clips with targets of pointing and touching pairs across two body sizes."""
    import pairing as P
    takes = []
    for cat in ('point_two', 'touch_two'):
        grid = g.two_target_grid(cat.startswith('touch'))
        for k, h in enumerate(heights):
            takes.append(g.generate_take(Body(h), g.TRAINING_STYLE, cat, [grid[k], grid[7 + k]],
                                         np.random.default_rng(seed + k)))
    return P.build_clips(takes, [(0, 1), (1, 0), (2, 3), (3, 2)], np.random.default_rng(seed), 'angle', True, length)


class ClosedLoop(unittest.TestCase):
    def test_angles_in_torch_equal_the_numpy_features(self):
        from features import input_rows
        from torch_geometry import angle_features_t
        r = np.random.default_rng(5)
        head, fwd, tip, target = (r.normal(size=(200, 3)) for _ in range(4))
        want = input_rows(head, fwd, tip, target, 1.0)[:, :12]
        got = angle_features_t(*(torch.from_numpy(v) for v in (head, fwd, tip, target))).numpy()
        np.testing.assert_allclose(got, want, atol=1e-7)   # arccos (numpy) against atan2 (torch)

    def test_row_from_true_outputs_is_the_avatar_row(self):
        # Pointing outputs are for 1.70 m and scaled back; touching ones are the avatar's own.
        from torch_geometry import avatar_row_from_output_t
        u, a, y, targets, pos_scale = paired_clips()
        self.assertEqual(targets.shape, a.shape[:2] + (3,))
        np.testing.assert_allclose(sorted(set(pos_scale.tolist())), [1.45 / 1.70, 1.0, 1.95 / 1.70], rtol=1e-6)
        row = avatar_row_from_output_t(torch.from_numpy(y).double(), torch.from_numpy(targets).double(),
                                       torch.from_numpy(pos_scale).double()[:, None].expand(-1, 30),
                                       torch.from_numpy(a[..., 12:16]).double())
        np.testing.assert_allclose(row.numpy(), a, atol=2e-5)

    def test_same_clips_with_or_without_targets(self):
        with_t = paired_clips()
        # build_clips draws the same random numbers either way.
        for x, w in zip(self._plain_clips(), with_t[:3]):
            np.testing.assert_array_equal(x, w)

    def _plain_clips(self):
        import pairing as P
        takes = []
        for cat in ('point_two', 'touch_two'):
            grid = g.two_target_grid(cat.startswith('touch'))
            for k, h in enumerate((1.45, 1.95)):
                takes.append(g.generate_take(Body(h), g.TRAINING_STYLE, cat, [grid[k], grid[7 + k]],
                                             np.random.default_rng(k)))
        return P.build_clips(takes, [(0, 1), (1, 0), (2, 3), (3, 2)], np.random.default_rng(0), 'angle')

    def model(self):
        torch.manual_seed(7)
        m = train.make_model('moe').double()
        return m

    def test_feeding_off_is_teacher_forcing(self):
        torch.set_num_threads(1)
        u, a, y, targets, pos_scale = (torch.from_numpy(v).double() for v in paired_clips())
        m = self.model()
        uw, aw = train.windows(u, a)
        m.train()
        torch.manual_seed(0)
        tf = m(uw, aw).reshape(len(u), 10, -1)
        torch.manual_seed(0)
        self.assertTrue(torch.equal(train.rollout_outputs(m, u, a, targets, pos_scale, 0.0), tf))
        # The sequential path with nothing fed back gives the same frames (eval mode:
        # batch-norm statistics are then the running ones, not the batch's).
        m.eval()
        tf = m(uw, aw).reshape(len(u), 10, -1)
        seq = train.rollout_outputs(m, u, a, targets, pos_scale, 1e-300)
        torch.testing.assert_close(seq, tf, atol=1e-12, rtol=0)

    def test_full_feedback_is_the_engine_loop(self):
        for length in (30, 50):
            with self.subTest(length=length):
                self.check_full_feedback(length)

    def check_full_feedback(self, length):
        # feed 1: frame 20 + k sees the true rows up to 19 and the network's own rows
        # 20..19+k, computed as rollout.py (the engine's loop) computes them.
        from features import avatar_row_from_output, scale_output_positions
        u, a, y, targets, pos_scale = paired_clips(length=length)
        n_out = length - 20
        self.assertEqual(u.shape[1], length)
        m = self.model().eval()
        got = train.rollout_outputs(m, *(torch.from_numpy(v).double() for v in (u, a, targets, pos_scale)),
                                    1.0).detach().numpy()
        rows = a.astype(np.float64).copy()
        want = np.zeros_like(got)
        with torch.no_grad():
            for k in range(n_out):
                yk = m(torch.from_numpy(u[:, k + 1:k + 21]).double(), torch.from_numpy(rows[:, k:k + 20])).numpy()
                want[:, k] = yk
                t = 20 + k
                if k < n_out - 1:
                    own = scale_output_positions(yk, pos_scale[:, None])
                    rows[:, t] = avatar_row_from_output(own, targets[:, t], a[:, t, 15])
        np.testing.assert_allclose(got, want, atol=1e-7)   # arccos (numpy) against atan2 (torch)
        uw, aw = train.windows(*(torch.from_numpy(v).double() for v in (u, a)))
        tf = m(uw, aw).reshape(len(u), n_out, -1).detach().numpy()
        np.testing.assert_allclose(got[:, 0], tf[:, 0], atol=1e-12)       # frame 20 sees only true rows
        self.assertGreater(np.abs(got[:, -1] - tf[:, -1]).max(), 1e-4)    # the last frame sees its own rows

    def test_gradient_flows_through_the_loop(self):
        u, a, y, targets, pos_scale = (torch.from_numpy(v).double() for v in paired_clips())
        m = self.model().eval()
        out = train.rollout_outputs(m, u, a, targets, pos_scale, 1.0)
        # Frame 21's output depends on frame 20's through the fed-back row.
        w = m.motion_decoder.b_l2
        g_last = torch.autograd.grad(out[:, 1].sum(), w, retain_graph=True)[0]
        g_direct = torch.autograd.grad(train.rollout_outputs(m, u, a, targets, pos_scale, 0.0)[:, 1].sum(), w)[0]
        self.assertGreater((g_last - g_direct).abs().max().item(), 1e-6)

    def test_rolled_out_loss_equals_teacher_forced_when_feeding_is_off(self):
        torch.set_num_threads(1)
        u, a, y, targets, pos_scale = (torch.from_numpy(v) for v in paired_clips())
        kw = dict(tip_weight=5.0, smooth_weight=1.0)
        t1 = train.Trainer(args(**kw))
        t2 = train.Trainer(args(closed_loop_prob=0.5, **kw))
        l1 = [t1.step(u, a, y) for _ in range(2)]
        l2 = [t2.step(u, a, y, targets, pos_scale, feed_prob=0.0) for _ in range(2)]
        self.assertEqual(l1, l2)
        for p1, p2 in zip(t1.model.parameters(), t2.model.parameters()):
            self.assertTrue(torch.equal(p1, p2))
        t3 = train.Trainer(args(closed_loop_prob=0.5, **kw))
        l3 = t3.step(u, a, y, targets, pos_scale, feed_prob=1.0, generator=torch.Generator().manual_seed(0))
        self.assertNotEqual(l3[0], l1[0][0])

    def test_jerk_loss_sees_jitter_not_offsets(self):
        u, a, y, targets, pos_scale = (torch.from_numpy(v).double() for v in paired_clips())
        out = y[:, 20:30]
        self.assertEqual(train.jerk_loss(out, out).item(), 0.0)
        shifted = out.clone()
        shifted[..., 6:9] += 0.05
        shifted[..., 15:18] += 0.05       # head, hand and so the tip 5 cm off: no jerk
        self.assertLess(train.jerk_loss(shifted, out).item(), 1e-12)
        noisy = out.clone()
        noisy[:, 4, 15] += 0.001          # a 1 mm blip of the wrist: third differences 1, 3, 3, 1 mm
        self.assertAlmostEqual(train.jerk_loss(noisy, out).item(), 2 * 8 * 0.001 / 7, places=9)
        # First differences: the blip enters and leaves (1 mm twice, wrist and tip) over 9 steps.
        self.assertAlmostEqual(train.velocity_loss(noisy, out).item(), 2 * 2 * 0.001 / 9, places=9)
        self.assertLess(train.velocity_loss(shifted, out).item(), 1e-12)

    def test_feed_probability_ramp(self):
        a = args(closed_loop_prob=0.8, closed_loop_start=10, closed_loop_ramp=4)
        self.assertEqual([train.feed_probability(a, e) for e in (0, 9, 10, 11, 13, 50)],
                         [0.0, 0.0, 0.2, 0.4, 0.8, 0.8])
        self.assertEqual(train.feed_probability(args(), 100), 0.0)


class Options(unittest.TestCase):
    def test_snapshots_and_weights_in_a_tiny_run(self):
        torch.set_num_threads(1)
        with tempfile.TemporaryDirectory() as d:
            takes_dir = tiny_touch_takes(d)
            out = os.path.join(d, 'run')
            train.main(['--takes', takes_dir, '--out', out, '--epochs-easy', '1', '--epochs-hard', '1',
                        '--easy-pairs', '2', '--hard-pairs', '2', '--batch', '2', '--tip-weight', '5',
                        '--smooth-weight', '1', '--snapshot-every-min', '1e-9', '--lr', '1e-2'])
            self.assertEqual(sorted(os.path.basename(f) for f in glob.glob(os.path.join(out, 'snapshots', '*'))),
                             ['epoch-00001.pt', 'epoch-00002.pt'])
            st = torch.load(os.path.join(out, 'snapshots', 'epoch-00001.pt'))
            self.assertEqual((st['epoch'], st['args']['tip_weight'], st['args']['smooth_weight']), (1, 5.0, 1.0))
            self.assertTrue(os.path.exists(os.path.join(out, 'model.pt')))
            # Fine-tuning the result with the closed loop: starts from its weights.
            out2 = os.path.join(d, 'run2')
            train.main(['--takes', takes_dir, '--out', out2, '--epochs-easy', '0', '--epochs-hard', '2',
                        '--easy-pairs', '2', '--hard-pairs', '2', '--batch', '2', '--tip-weight', '5',
                        '--smooth-weight', '1', '--lr', '1e-2', '--ema', '0.9', '--init', os.path.join(out, 'model.pt'),
                        '--closed-loop-prob', '1', '--closed-loop-ramp', '2'])
            st = torch.load(os.path.join(out2, 'checkpoint.pt'))
            self.assertEqual([h['feed_prob'] for h in st['history']], [0.5, 1.0])
            self.assertTrue(all(np.isfinite(h['rec']) for h in st['history']))

    def test_two_phase_schedule(self):
        # Teacher-forced 30-frame clips before the switch (the plain run's first epoch
        # exactly), then --clip-frames clips with the closed loop ramping from the switch.
        torch.set_num_threads(1)
        with tempfile.TemporaryDirectory() as d:
            takes_dir = tiny_touch_takes(d)
            common = ['--takes', takes_dir, '--epochs-easy', '0', '--easy-pairs', '2', '--hard-pairs', '2',
                      '--batch', '2', '--tip-weight', '5', '--jerk-weight', '1', '--lr', '1e-2']
            hist = lambda out: torch.load(os.path.join(out, 'checkpoint.pt'))
            train.main(common + ['--out', os.path.join(d, 'plain'), '--epochs-hard', '1'])
            train.main(common + ['--out', os.path.join(d, 'two'), '--epochs-hard', '2', '--closed-loop-prob', '1',
                                 '--closed-loop-ramp', '2', '--clip-frames', '40', '--long-clips-from', '1'])
            plain, two_ph = hist(os.path.join(d, 'plain')), hist(os.path.join(d, 'two'))
            self.assertEqual(two_ph['switch_epoch'], 1)
            self.assertEqual([(h['clip_frames'], h['feed_prob']) for h in two_ph['history']],
                             [(30, 0.0), (40, 0.5)])
            self.assertEqual(two_ph['history'][0]['rec'], plain['history'][0]['rec'])
            self.assertTrue(all(np.isfinite(h['rec']) for h in two_ph['history']))
            # --closed-loop-lr caps the rate from the switch on: the run's own history.
            train.main(common + ['--out', os.path.join(d, 'capped'), '--epochs-hard', '3', '--closed-loop-prob', '1',
                                 '--clip-frames', '40', '--long-clips-from', '1', '--closed-loop-lr', '2e-3'])
            capped = hist(os.path.join(d, 'capped'))['history']
            self.assertEqual([h['lr'] for h in capped], [1e-2, 2e-3, 2e-3])
            self.assertEqual(capped[0]['rec'], plain['history'][0]['rec'])
            # By time: the first epoch that starts past the minutes, then kept (resume).
            by_time = args(long_clips_after_min=41.0)
            self.assertEqual([train.switch_epoch_now(by_time, e, t, None) for e, t in ((600, 2459.0), (601, 2460.0))],
                             [None, 601])
            self.assertEqual(train.switch_epoch_now(by_time, 700, 10.0, 601), 601)
            self.assertEqual(train.switch_epoch_now(args(long_clips_from=5), 0, 0.0, None), 5)

    def test_closed_loop_lr_caps_from_the_closed_loop_on(self):
        decay = train.LR_DECAY
        # Plain closed loop from --closed-loop-start 4: the decayed rate before, the cap after.
        a = args(lr=1e-2, closed_loop_prob=1.0, closed_loop_start=4, closed_loop_lr=5e-3)
        self.assertEqual([train.scheduled_lr(a, e) for e in (0, 3, 4, 9)], [1e-2, 1e-2 * decay ** 3, 5e-3, 5e-3])
        # A cap above the decayed rate changes nothing; no cap, no closed loop: the decay alone.
        self.assertEqual(train.scheduled_lr(args(lr=1e-2, closed_loop_prob=1.0, closed_loop_lr=0.5), 7),
                         1e-2 * decay ** 7)
        self.assertEqual(train.scheduled_lr(args(lr=1e-2, closed_loop_lr=5e-3), 7), 1e-2 * decay ** 7)
        # Two-phase: nothing until the switch epoch is known, then from it.
        tp = args(lr=1e-2, closed_loop_prob=1.0, long_clips_after_min=41.0, closed_loop_lr=5e-3)
        self.assertEqual(train.scheduled_lr(tp, 600, None), 1e-2 * decay ** 600)
        self.assertEqual([train.scheduled_lr(tp, e, 601) for e in (600, 601)], [1e-2 * decay ** 600, 5e-3])

    def test_a_diverged_run_stops_and_keeps_its_last_finite_checkpoint(self):
        torch.set_num_threads(1)
        with tempfile.TemporaryDirectory() as d:
            takes_dir = tiny_touch_takes(d)
            out = os.path.join(d, 'run')
            common = ['--takes', takes_dir, '--out', out, '--epochs-easy', '0', '--easy-pairs', '2',
                      '--hard-pairs', '4', '--batch', '2']
            with contextlib.redirect_stdout(io.StringIO()):
                train.main(common + ['--epochs-hard', '1', '--lr', '1e-3'])  # one finite epoch
            # Resumed at a learning rate no run survives: the weights overflow in the next epoch.
            with contextlib.redirect_stdout(io.StringIO()), self.assertRaises(SystemExit) as e:
                train.main(common + ['--epochs-hard', '5', '--lr', '1e30', '--resume'])
            message = str(e.exception.code)
            self.assertIn('train.py: epoch 2: a loss is not finite', message)
            st = torch.load(os.path.join(out, 'checkpoint.pt'))
            self.assertEqual(st['epoch'], 1)
            self.assertTrue(all(np.isfinite([h['rec'], h['gen'], h['dis']]).all() for h in st['history']))
            self.assertTrue(all(torch.isfinite(v).all() for v in st['model'].values() if v.is_floating_point()))

    def test_clip_frames_must_leave_output_frames(self):
        # Refused by name before any take is read (no takes folder needed).
        err = io.StringIO()
        with contextlib.redirect_stderr(err), self.assertRaises(SystemExit) as e:
            train.main(['--takes', '/nonexistent', '--out', '/nonexistent/out', '--clip-frames', '20'])
        self.assertEqual(e.exception.code, 2)
        self.assertIn('--clip-frames 20: a clip needs more than the window', err.getvalue())


class ShipCommand(unittest.TestCase):
    BASE = dict(takes='T', out='O', model='moe', seed=1, lr=0.03, budget_min=59.7, epochs_easy=10,
                epochs_hard=3000, easy_pairs=1000, hard_pairs=60, batch=32, threads=1, optimizer='sgd', ema=0.998)
    PLAIN = ('cd weights/training && /usr/bin/python3 train.py --takes T --out O --model moe --seed 1 --lr 0.03 '
             '--budget-min {b} --epochs-easy 10 --epochs-hard {h} --easy-pairs 1000 --hard-pairs 60 --batch 32 '
             '--threads 1 --optimizer sgd --ema 0.998')

    def test_defaults_give_the_earlier_command(self):
        import ship
        # Earlier models' training.json has none of the later options; a default value is not written.
        self.assertEqual(ship.train_command(self.BASE), self.PLAIN.format(b='59.7', h='3000'))
        self.assertEqual(ship.train_command(dict(self.BASE, tip_weight=0.0, long_clips_after_min=-1.0, init=None)),
                         self.PLAIN.format(b='59.7', h='3000'))

    def test_reproduce_exactly_uses_the_switch_epoch(self):
        import ship
        args = dict(self.BASE, tip_weight=15.0, closed_loop_prob=1.0, clip_frames=50, long_clips_after_min=41.0)
        self.assertEqual(ship.train_command(args), self.PLAIN.format(b='59.7', h='3000')
                         + ' --tip-weight 15.0 --closed-loop-prob 1.0 --clip-frames 50 --long-clips-after-min 41.0')
        self.assertEqual(ship.train_command(dict(self.BASE, no_touch_scaling=True, gating_lr_mult=5.0)),
                         self.PLAIN.format(b='59.7', h='3000') + ' --gating-lr-mult 5.0 --no-touch-scaling')
        info = {'args': args, 'stopped_by_budget': True, 'epochs_done': 740, 'switch_epoch': 625}
        self.assertEqual(ship.train_command(ship.exact_args(info)), self.PLAIN.format(b='1000000000.0', h='730')
                         + ' --tip-weight 15.0 --closed-loop-prob 1.0 --clip-frames 50 --long-clips-from 625')


class GatingLearningRate(unittest.TestCase):
    def test_gating_steps_scale_and_the_rest_do_not(self):
        torch.set_num_threads(1)
        g = torch.Generator().manual_seed(0)
        batch = (torch.randn(32, 30, 16, generator=g), torch.randn(32, 30, 16, generator=g),
                 torch.randn(32, 30, 21, generator=g))
        deltas = []
        for mult in (1.0, 4.0):
            tr = train.Trainer(args(gating_lr_mult=mult))
            before = {n: p.detach().clone() for n, p in tr.model.named_parameters()}
            self.assertEqual(tr.set_lr(), 3e-2)
            tr.step(*batch)
            deltas.append({n: p.detach() - before[n] for n, p in tr.model.named_parameters()})
        gating = [n for n in deltas[0] if n.startswith('gating_network.')]
        self.assertEqual(len(gating), 8)
        for n in deltas[0]:
            if n in gating:    # the first SGD step is lr x gradient, the same gradient
                torch.testing.assert_close(deltas[1][n], 4.0 * deltas[0][n], rtol=1e-3, atol=1e-6)   # float32 rounding of p
            else:
                self.assertTrue(torch.equal(deltas[1][n], deltas[0][n]), n)
        self.assertGreater(max(float(deltas[0][n].abs().max()) for n in gating), 1e-4)   # far above that rounding


class ChooseCaches(unittest.TestCase):
    def test_one_cache_per_validation_set(self):
        import choose
        self.assertEqual(choose.val_tag(choose.DEFAULT_VAL), '')          # the old caches keep their names
        self.assertEqual(choose.val_tag('/x/out/takes-val5/train'), '-takes-val5')
        self.assertEqual(choose.val_tag('/x/out/takes-val5/'), '-takes-val5')
        self.assertNotEqual(choose.val_tag('/x/a/train'), choose.val_tag('/x/b/train'))


class TouchDepth(unittest.TestCase):
    def test_depth_split(self):
        import touch_depth
        head, target = np.array([0.0, 0.0, 0.0]), np.array([0.0, -0.3, 0.4])   # ray 0.5 m long
        ray = target / 0.5
        side = np.array([1.0, 0.0, 0.0])
        along, across = touch_depth.depth_split(target + 0.02 * ray + 0.01 * side, head, target)
        self.assertAlmostEqual(along, 0.02, places=12)
        self.assertAlmostEqual(across, 0.01, places=12)
        along, across = touch_depth.depth_split(target - 0.03 * ray, head, target)   # short of the target
        self.assertAlmostEqual(along, -0.03, places=12)
        self.assertAlmostEqual(across, 0.0, places=12)

    def test_depth_slope(self):
        import touch_depth
        d = np.linspace(0.3, 0.6, 7)
        fixed = touch_depth.slopes({'p': list(zip(d, 0.40 - d))})       # a fixed depth of 0.40 m
        follows = touch_depth.slopes({'p': list(zip(d, 0.01 + 0 * d))})  # 1 cm beyond, every distance
        cells = lambda rows: [c.strip() for c in rows[0].strip('|').split('|')]
        self.assertEqual(cells(fixed)[:3], ['p', '0.30-0.60', '7'])
        np.testing.assert_allclose([float(c) for c in cells(fixed)[3:]], [-10.0, -5.0])   # 5 cm short at 0.45 m
        np.testing.assert_allclose([float(c) for c in cells(follows)[3:]], [0.0, 1.0], atol=1e-9)
        self.assertEqual(touch_depth.slopes({'p': [(0.45, 0.0)] * 3}), [])   # one distance: no slope


if __name__ == '__main__':
    unittest.main()
