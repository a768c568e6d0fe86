import unittest

import numpy as np

from tests import helpers  # noqa: F401
import generator as g
import pairing as P
from body import Body
from takes import STATES, completion_frames, state_segments


def two_takes(category='touch_two', seeds=(1, 2)):
    touching = category.startswith('touch')
    grid = g.two_target_grid(touching)
    people = g.test_people(1)
    a = g.generate_take(Body(1.70), g.TRAINING_STYLE, category, [grid[0], grid[7]],
                        np.random.default_rng(seeds[0]))
    b = g.generate_take(Body(1.72), people[1][2], category, [grid[12], grid[3]],
                        np.random.default_rng(seeds[1]))
    return a, b


class Pairing(unittest.TestCase):
    def test_states_line_up(self):
        for category in g.CATEGORY_IDS:
            a, b = two_takes(category) if category.endswith('two') else self._singles(category)
            self.assertNotEqual(a.n_frames, b.n_frames)
            pa, pb = P.pair_takes(a, b)
            np.testing.assert_array_equal(pa.state, pb.state)
            self.assertEqual(completion_frames(pa), completion_frames(pb))
            # Each common state is as long as the longer of the two originals.
            for (s, x0, x1), (_, y0, y1), (_, z0, z1) in zip(
                    state_segments(pa.state), state_segments(a.state), state_segments(b.state)):
                self.assertEqual(x1 - x0, max(y1 - y0, z1 - z0), STATES[s])

    def _singles(self, category):
        touching = category.startswith('touch')
        grid = g.single_targets(touching)
        a = g.generate_take(Body(1.70), g.TRAINING_STYLE, category, [grid[2]], np.random.default_rng(4))
        b = g.generate_take(Body(1.70), g.test_people(1)[0][2], category, [grid[9]], np.random.default_rng(5))
        return a, b

    def test_warp_is_monotone_and_hits_state_boundaries(self):
        a, b = two_takes()
        seg_a, seg_b = state_segments(a.state), state_segments(b.state)
        lengths = P.common_timeline(seg_a, seg_b)
        fine = np.linspace(0, sum(lengths) - 1, 5000)
        for segs, take in ((seg_a, a), (seg_b, b)):
            w = P.warp_function(segs, lengths)
            self.assertTrue(np.all(np.diff(w(fine)) > 0), 'strictly increasing')
            starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
            np.testing.assert_allclose(w(starts), [s for _, s, _ in segs], atol=1e-9)
            self.assertAlmostEqual(float(w(sum(lengths) - 1)), take.n_frames - 1, places=9)
            # Every common frame of state k maps inside source state k.
            frames = np.arange(sum(lengths))
            src = w(frames)
            common_state = np.repeat([s for s, _, _ in segs], lengths)
            src_state = take.state[np.floor(src + 1e-9).astype(int)]
            np.testing.assert_array_equal(src_state, common_state)

    def test_completion_pose_survives_warping(self):
        a, b = two_takes()
        pa, pb = P.pair_takes(a, b)
        for orig, warped in ((a, pa), (b, pb)):
            for f0, f1 in zip(completion_frames(orig), completion_frames(warped)):
                np.testing.assert_allclose(warped.tip[f1], orig.tip[f0], atol=1e-12)
                np.testing.assert_allclose(warped.target[f1], orig.target[f0], atol=1e-12)

    def test_other_category_or_states_rejected(self):
        a, _ = two_takes('touch_two')
        c, _ = self._singles('touch_one')
        with self.assertRaises(P.PairingError):
            P.pair_takes(a, c)

    def test_clips_of_30_with_overlap_10(self):
        a, b = two_takes()
        u, av, y = P.pair_clips(a, b)
        pa, pb = P.pair_takes(a, b)
        self.assertEqual(u.shape[1:], (30, 16))
        self.assertEqual(y.shape[1:], (30, 21))
        self.assertEqual(len(u), (pa.n_frames - 30) // 20 + 1)
        np.testing.assert_array_equal(u[0, 20:30], u[1, 0:10])     # the 10 shared frames
        np.testing.assert_allclose(y[1], P.take_outputs(pb)[20:50])

    def test_scale_about_the_head(self):
        a, _ = two_takes()
        s = P.scaled(a, 1.1)
        self.assertAlmostEqual(s.height_m, 1.70 * 1.1)
        np.testing.assert_allclose(s.tip - s.head_pos, 1.1 * (a.tip - a.head_pos))
        # Directions from the head do not change, so the angle features do not.
        np.testing.assert_allclose(P.take_rows(s)[:, :12], P.take_rows(a)[:, :12], atol=1e-9)
        self.assertAlmostEqual(P.take_rows(s)[0, 15], 1.1)


class SizesAndPosRot(unittest.TestCase):
    def test_pairs_cross_body_sizes(self):
        grid = g.single_targets(False)
        takes = [g.generate_take(Body(h), g.TRAINING_STYLE, 'point_one', [grid[k]], np.random.default_rng(k))
                 for k, h in enumerate((1.40, 1.40, 2.00, 2.00))]
        pairs = P.sample_pairs(takes, np.random.default_rng(3), 40)
        self.assertTrue(any(takes[i].height_m != takes[j].height_m for i, j in pairs))
        # Pointing outputs are divided back to 1.70 m: a 2.00 m person's pose is a 1.70 m one.
        y = P.take_outputs(takes[2])
        np.testing.assert_allclose(y[0, 15:18], takes[2].hand_pos[0] * 1.70 / 2.00)

    def test_touch_share(self):
        takes = []
        for cat in ('point_two', 'touch_two'):
            grid = g.two_target_grid(cat.startswith('touch'))
            takes += [g.generate_take(Body(1.70), g.TRAINING_STYLE, cat, [grid[k], grid[k + 1]],
                                      np.random.default_rng(k), noise=False) for k in range(3)]
        old = P.sample_pairs(takes, np.random.default_rng(5), 200)
        self.assertEqual(P.sample_pairs(takes, np.random.default_rng(5), 200, None), old)   # default unchanged
        for share in (0.0, 0.8, 1.0):
            pairs = P.sample_pairs(takes, np.random.default_rng(5), 400, share)
            touching = np.mean([takes[i].touching for i, _ in pairs])
            self.assertTrue(all(takes[i].category == takes[j].category for i, j in pairs))
            self.assertLess(abs(touching - share), 0.06, share)
        self.assertLess(abs(np.mean([takes[i].touching for i, _ in old]) - 0.5), 0.1)

    def test_no_touch_scaling(self):
        grid = g.single_targets(True)
        takes = [g.generate_take(Body(h), g.TRAINING_STYLE, 'touch_one', [grid[k]], np.random.default_rng(k),
                                 noise=False) for k, h in enumerate((1.50, 1.90))]
        plain = [P.pair_clips(takes[0], takes[1], 'angle')]
        off = P.build_clips(takes, [(0, 1)], np.random.default_rng(0), 'angle', touch_scales=False)
        for a, b in zip(off, plain[0]):
            np.testing.assert_array_equal(a, b.astype(np.float32))          # the takes as they are
        # With the scaling some draw of 0.9 or 1.1 changes the scale input (last column).
        on = P.build_clips(takes, [(0, 1)] * 6, np.random.default_rng(0), 'angle')
        self.assertGreater(len(np.unique(np.round(on[0][:, :, 15], 5))), 1)
        self.assertEqual(len(np.unique(np.round(off[0][:, :, 15], 5))), 1)

    def test_posrot_rows_and_scales(self):
        a, b = two_takes('point_two')
        rows = P.posrot_rows(a)
        self.assertEqual(rows.shape, (a.n_frames, 25))
        np.testing.assert_allclose(rows[:, 0:3], a.head_pos)
        np.testing.assert_allclose(rows[:, 9:12], a.hand_pos)
        np.testing.assert_allclose(rows[:, 18:21], a.tip)
        np.testing.assert_allclose(rows[:, 21:24], P.take_rows(a)[:, 12:15])
        self.assertAlmostEqual(rows[0, 24], 1.0)
        # Pos-rot: pointing is scaled too (section 5.1.1) and outputs are the avatar's own.
        s = P.scaled(a, 1.1)
        self.assertAlmostEqual(P.posrot_rows(s)[0, 24], 1.1)
        np.testing.assert_allclose(P.take_outputs(s, 'posrot')[:, 15:18], s.hand_pos)
        u, av, y = P.build_clips([a, b], [(0, 1)] * 8, np.random.default_rng(0), 'posrot')
        self.assertEqual(u.shape[2], 25)
        self.assertGreater(len(np.unique(np.round(av[:, 0, 24], 6))), 1)


if __name__ == '__main__':
    unittest.main()
