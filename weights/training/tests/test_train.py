import argparse
import unittest

import torch

from tests import helpers  # noqa: F401
import train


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


if __name__ == '__main__':
    unittest.main()
