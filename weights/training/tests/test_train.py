import argparse
import glob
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


class Options(unittest.TestCase):
    def test_snapshots_and_weights_in_a_tiny_run(self):
        torch.set_num_threads(1)
        with tempfile.TemporaryDirectory() as d:
            takes_dir = os.path.join(d, 'takes')
            os.makedirs(takes_dir)
            grid, two = g.single_targets(True), g.two_target_grid(True)
            for k, (h, cat, tg) in enumerate([(1.45, 'touch_one', [grid[0]]), (1.95, 'touch_one', [grid[5]]),
                                              (1.45, 'touch_two', [two[0], two[4]]),
                                              (1.95, 'touch_two', [two[2], two[9]])]):
                write_take(g.generate_take(Body(h), g.TRAINING_STYLE, cat, tg, np.random.default_rng(k)),
                           os.path.join(takes_dir, f'{k}.csv'))
            out = os.path.join(d, 'run')
            train.main(['--takes', takes_dir, '--out', out, '--epochs-easy', '1', '--epochs-hard', '1',
                        '--easy-pairs', '2', '--hard-pairs', '2', '--batch', '2', '--tip-weight', '5',
                        '--smooth-weight', '1', '--snapshot-every-min', '1e-9', '--lr', '1e-2'])
            self.assertEqual(sorted(os.path.basename(f) for f in glob.glob(os.path.join(out, 'snapshots', '*'))),
                             ['epoch-00001.pt', 'epoch-00002.pt'])
            st = torch.load(os.path.join(out, 'snapshots', 'epoch-00001.pt'))
            self.assertEqual((st['epoch'], st['args']['tip_weight'], st['args']['smooth_weight']), (1, 5.0, 1.0))
            self.assertTrue(os.path.exists(os.path.join(out, 'model.pt')))


if __name__ == '__main__':
    unittest.main()
