"""Tests of naturalness.py (FMD, clips, the autoencoder), run from test_model.py."""
import unittest

import numpy as np
import torch

from tests import helpers  # noqa: F401
import naturalness as N


def rotation(rng, n):
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return q


class FrechetDistance(unittest.TestCase):
    def test_two_gaussians_against_the_closed_form(self):
        # Commuting covariances C_i = Q diag(s_i^2) Q^T: the distance is
        # |mu1 - mu2|^2 + sum (s1 - s2)^2 (Dowson and Landau).
        rng = np.random.default_rng(4)
        q = rotation(rng, 5)
        s1, s2 = rng.uniform(0.5, 2.0, 5), rng.uniform(0.5, 2.0, 5)
        mu1, mu2 = rng.normal(size=5), rng.normal(size=5)
        c1, c2 = q @ np.diag(s1 ** 2) @ q.T, q @ np.diag(s2 ** 2) @ q.T
        want = np.sum((mu1 - mu2) ** 2) + np.sum((s1 - s2) ** 2)
        self.assertAlmostEqual(N.frechet_distance(mu1, c1, mu2, c2), want, places=8)
        # Non-commuting, 1-D projections aside: d(a, b) = d(b, a) and d(a, a) = 0.
        c3 = rotation(rng, 5) @ np.diag(s2 ** 2) @ rotation(rng, 5).T
        c3 = c3 @ c3.T
        self.assertAlmostEqual(N.frechet_distance(mu1, c1, mu2, c3), N.frechet_distance(mu2, c3, mu1, c1), places=6)
        self.assertAlmostEqual(N.frechet_distance(mu1, c3, mu1, c3), 0.0, places=6)

    def test_sampled_sets_approach_the_closed_form(self):
        rng = np.random.default_rng(5)
        a = rng.normal([0.0, 1.0, 0.0], [1.0, 2.0, 0.5], size=(200000, 3))
        b = rng.normal([1.0, 1.0, 0.0], [1.0, 1.0, 0.5], size=(200000, 3))
        self.assertAlmostEqual(N.fmd(a, b), 1.0 + 1.0, delta=0.03)

    def test_a_clip_set_against_itself_is_zero(self):
        rng = np.random.default_rng(6)
        feats = rng.normal(size=(300, 40))
        self.assertAlmostEqual(N.fmd(feats, feats), 0.0, places=6)
        self.assertGreater(N.fmd(feats, feats + 0.5), 0.25 * 40 * 0.99)


class Clips(unittest.TestCase):
    def test_segmentation_30_frames_15_overlap(self):
        motion = np.arange(100 * 21, dtype=float).reshape(100, 21)
        clips = N.segment(motion)
        self.assertEqual(clips.shape, (5, 30, 21))          # starts 0, 15, 30, 45, 60
        for k, c in enumerate(clips):
            np.testing.assert_array_equal(c, motion[15 * k:15 * k + 30])
        np.testing.assert_array_equal(clips[0, 15:], clips[1, :15])
        self.assertEqual(N.segment(motion[:29]).shape, (0, 30, 21))
        self.assertEqual(N.segment(motion[:30]).shape, (1, 30, 21))

    def test_motion_scale_about_the_head_and_output_round_trip(self):
        import generator as g
        from body import Body
        from pairing import take_outputs
        take = g.generate_take(Body(1.70), g.TRAINING_STYLE, 'touch_one', [g.single_targets(True)[2]],
                               np.random.default_rng(2))
        m, m11 = N.motion_from_take(take), N.motion_from_take(take, 1.1)
        np.testing.assert_allclose(m11[:, 18:21] - m11[:, 0:3], 1.1 * (m[:, 18:21] - m[:, 0:3]), atol=1e-12)
        np.testing.assert_allclose(m11[:, 3:9], m[:, 3:9])
        np.testing.assert_allclose(N.motion_from_output(take_outputs(take)), m, atol=1e-9)

    def test_reconstruction_errors_in_cm_and_degrees(self):
        clips = np.zeros((2, 30, 21))
        clips[..., 5] = clips[..., 7] = clips[..., 14] = clips[..., 16] = 1.0   # forward z, up y
        shifted = clips.copy()
        shifted[..., 18] += 0.03                                              # fingertip 3 cm off
        pos, rot = N.reconstruction_errors(clips, shifted)
        self.assertAlmostEqual(pos, 1.0, places=9)                             # 3 cm over 3 joints
        self.assertAlmostEqual(rot, 0.0, places=9)
        turned = clips.copy()
        a = np.radians(10.0)
        turned[..., 3:6] = [np.sin(a), 0.0, np.cos(a)]                         # head yawed 10 deg
        self.assertAlmostEqual(N.reconstruction_errors(clips, turned)[1], 5.0, places=4)

    def test_autoencoder_learns_and_is_deterministic(self):
        torch.set_num_threads(1)
        rng = np.random.default_rng(3)
        t = np.linspace(0, 1, 30)
        clips = np.stack([np.sin(2 * np.pi * (f * t[:, None] + p)) * np.ones((1, 21))
                          for f, p in rng.uniform(0.2, 1.0, size=(64, 2))])
        runs = []
        for _ in range(2):
            *_, (_, model, _) = list(N.train_autoencoder(clips, clips, epochs=40, log=lambda s: None))
            runs.append(N.features(model, clips))
        np.testing.assert_array_equal(runs[0], runs[1])
        err = np.abs(N.reconstruct(model, clips) - clips).mean()
        self.assertLess(err, 0.25 * np.abs(clips - clips.mean(0)).mean())
        self.assertEqual(runs[0].shape, (64, 2 * 16))


if __name__ == '__main__':
    unittest.main()
