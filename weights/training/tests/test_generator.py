import contextlib
import io
import os
import unittest

import numpy as np

from tests import helpers  # noqa: F401
import generator as g
from body import Body
from features import normalize, quat_to_matrix
from takes import STATES, completion_frames, state_segments

HOLD = STATES.index('Hold')


def distance_to_ray(point, origin, through):
    d = normalize(through - origin)
    v = point - origin
    return np.linalg.norm(v - np.sum(v * d, axis=-1, keepdims=True) * d, axis=-1)


class HandFrame(unittest.TestCase):
    """The hand frame of the official checkpoints (and of ik/'s default skeleton):
    right axis along the fingers, up out of the back of the hand, r = u x f."""

    def test_fingers_along_right_axis_and_frame_proper(self):
        body = Body(1.70)
        take = g.generate_take(body, g.TRAINING_STYLE, 'point_one', [np.array([0.3, -0.1, 1.5])],
                               np.random.default_rng(0), noise=False)
        r = quat_to_matrix(take.hand_quat)
        to_tip = normalize(take.tip - take.hand_pos)
        along = np.einsum('ni,ni->n', r[:, :, 0], to_tip)
        self.assertGreater(along.min(), 0.99)   # the fingertip lies on the right axis (0.165 vs 0.015 m)
        np.testing.assert_allclose(np.cross(r[:, :, 1], r[:, :, 2]), r[:, :, 0], atol=1e-6)
        np.testing.assert_allclose(np.linalg.det(r), 1.0, atol=1e-6)


class CompletionStates(unittest.TestCase):
    """The CS definitions of section 3.1, to 1 mm, on every Hold frame (before noise)."""

    def cases(self):
        rng = np.random.default_rng(3)
        styles = [('train', 1.70, g.TRAINING_STYLE)] + [(n, h, s) for n, h, s in g.test_people(1)]
        for _, height, style in styles:
            for category in g.CATEGORY_IDS:
                touching = category.startswith('touch')
                grid = g.two_target_grid(touching) if category.endswith('two') else g.single_targets(touching)
                for k in range(4):
                    n = 2 if category.endswith('two') else 1
                    picks = rng.choice(len(grid), size=n, replace=False)
                    targets = [grid[i] for i in picks]
                    yield height, style, category, targets, g.generate_take(
                        Body(height), style, category, targets, np.random.default_rng(k), noise=False)

    def test_completion_states_to_1mm(self):
        checked = 0
        for height, style, category, targets, take in self.cases():
            hold = take.state == HOLD
            if category.startswith('touch'):
                err = np.linalg.norm(take.tip - take.target, axis=1)
            else:
                err = distance_to_ray(take.tip, take.head_pos, take.target)
                # At a comfortable reach: in front of the eyes, within the arm's length.
                reach = np.linalg.norm(take.tip[hold] - Body(height).right_shoulder, axis=1)
                self.assertTrue(np.all(reach < Body(height).arm_length))
                self.assertTrue(np.all(np.sum((take.tip - take.head_pos) * (take.target - take.head_pos), 1)[hold] > 0))
            self.assertLess(err[hold].max(), 1e-3, f'{category} {height}')
            # The target the Hold frames see is one of the grid targets.
            for s, a, e in state_segments(take.state):
                if s == HOLD:
                    self.assertTrue(min(np.abs(take.target[a:e] - t).max() for t in targets) < 1e-9)
            checked += hold.sum()
        self.assertGreater(checked, 1000)

    def test_noise_is_about_a_millimetre(self):
        body = Body(1.70)
        tgt = [g.cylinder_point(17.5, 0.0, 1.5)]
        clean = g.generate_take(body, g.TRAINING_STYLE, 'point_one', tgt, np.random.default_rng(1), noise=False)
        noisy = g.generate_take(body, g.TRAINING_STYLE, 'point_one', tgt, np.random.default_rng(1), noise=True)
        dev = np.linalg.norm(noisy.tip - clean.tip, axis=1)
        self.assertGreater(dev.mean(), 0.2e-3)
        self.assertLess(dev.mean(), 2e-3)


class MotionFacts(unittest.TestCase):
    def take(self, category='point_one', targets=None, seed=0, height=1.70, style=g.TRAINING_STYLE):
        targets = targets or [g.cylinder_point(52.5, 0.5, 1.5)]
        return g.generate_take(Body(height), style, category, targets, np.random.default_rng(seed), noise=False)

    def test_head_leads_hand_and_turns_part_way(self):
        for seed in range(5):
            t = self.take(seed=seed)
            segs = {STATES[s]: (a, e) for s, a, e in state_segments(t.state)[:4]}
            lead_frames = segs['Begin'][0] - segs['Gaze'][0]
            self.assertGreaterEqual(lead_frames, 3 - 1)        # 100 ms at 30 fps, frame rounding
            self.assertLessEqual(lead_frames, 9 + 1)
            f = quat_to_matrix(t.head_quat)[:, :, 2]
            yaw = np.degrees(np.arctan2(f[:, 0], f[:, 2]))
            cs = completion_frames(t)[0]
            self.assertGreater(yaw[cs], 0.3 * 52.5)
            self.assertLess(yaw[cs], 0.95 * 52.5)
            # The hand is still at rest when the head starts turning.
            a = segs['Gaze'][0]
            self.assertLess(np.linalg.norm(t.tip[a] - t.tip[0]), 1e-6)
            self.assertGreater(abs(yaw[segs['Begin'][0]]), 0.1)

    def test_target_moves_linearly_in_transition(self):
        a, b = g.cylinder_point(-70, 0.0, 1.5), g.cylinder_point(35, 0.5, 1.5)
        t = self.take('point_two', [a, b])
        trans = t.state == STATES.index('Transition')
        frac = (t.target[trans] - a) @ (b - a) / ((b - a) @ (b - a))
        steps = np.diff(frac)
        inner = steps[(frac[1:] < 1 - 1e-9) & (frac[:-1] > 1e-9)]
        self.assertTrue(np.all(steps >= -1e-12))
        self.assertLess(inner.max() - inner.min(), 1e-9)      # constant speed
        off = np.linalg.norm((t.target[trans] - a) - np.outer(frac, b - a), axis=1)
        self.assertLess(off.max(), 1e-9)                      # on the segment

    def test_curved_path_and_correction(self):
        t = self.take()
        segs = {STATES[s]: (a, e) for s, a, e in state_segments(t.state)[:4]}
        a, e = segs['Begin'][0], segs['Hold'][0]
        p0, p1 = t.tip[a], t.tip[e]
        dev = distance_to_ray(t.tip[a:e], p0, p1)
        self.assertGreater(dev.max(), 0.01)                   # not a straight line
        speed = np.linalg.norm(np.diff(t.tip[a:e + 1], axis=0), axis=1) * 30
        peaks = np.sum((speed[1:-1] > speed[:-2]) & (speed[1:-1] >= speed[2:]))
        self.assertGreaterEqual(peaks, 1)

    def test_proportions_scale_with_height(self):
        short, tall = Body(1.61), Body(1.79)
        self.assertAlmostEqual(tall.arm_length / short.arm_length, 1.79 / 1.61)
        np.testing.assert_allclose(tall.right_shoulder / short.right_shoulder, 1.79 / 1.61)

    def test_test_styles_differ_from_training(self):
        for _, _, s in g.test_people(1):
            self.assertNotEqual(s, g.TRAINING_STYLE)
        self.assertEqual(len({s for _, _, s in g.test_people(1)}), 3)

    def test_hand_roll_varies_between_people(self):
        rolls = {round(s.roll_deg, 3) for _, _, s in g.test_people(1)} | {g.TRAINING_STYLE.roll_deg}
        self.assertEqual(len(rolls), 4)


class People(unittest.TestCase):
    def test_more_test_heights_leave_the_first_three_alone(self):
        base, more = g.test_people(1), g.test_people(1, [1.45, 1.95])
        self.assertEqual(base, more[:3])
        self.assertEqual([p[0] for p in more[3:]], ['test-145', 'test-195'])
        self.assertNotEqual(more[3][2], more[4][2])

    def test_heights_argument(self):
        self.assertEqual(g.heights_arg('1.40,2.00'), [1.40, 2.00])
        for bad in ('1.4,x', '0.3'):
            with self.assertRaises(Exception):
                g.heights_arg(bad)


class DrawnTouchDistances(unittest.TestCase):
    """Issue 16: touching targets at distances drawn per take (--touch-distances)."""
    RANGE = (0.30, 0.60)

    def takes(self, height=1.40, seed=1, touch_range=RANGE, scaled=True):
        return g.person_takes('train-x', height, g.TRAINING_STYLE, seed, 1, 6, touch_range, scaled)

    @staticmethod
    def horizontal(p):
        return float(np.hypot(p[0], p[2]))

    def test_distances_within_range_and_pairs_differ(self):
        for height, scaled in ((1.40, True), (2.00, True), (1.40, False), (2.00, False)):
            s = height / 1.70 if scaled else 1.0
            lo, hi = self.RANGE[0] * s, self.RANGE[1] * s
            seen = []
            for name, take in self.takes(height, scaled=scaled):
                targets = np.array(take.extra['targets'].split(), float).reshape(-1, 3)
                if not take.touching:
                    continue
                d = [self.horizontal(t) for t in targets]
                seen += d
                for v in d:
                    self.assertTrue(lo - 2e-4 <= v <= hi + 2e-4, f'{name}: {v} outside {lo}..{hi}')
                if len(d) == 2:
                    self.assertGreaterEqual(abs(d[0] - d[1]), g.MIN_PAIR_DISTANCE_GAP_M * s - 2e-4, name)
                # The fingertip is on the drawn target in the Hold frames (1 mm plus noise).
                hold = take.state == HOLD
                self.assertLess(np.linalg.norm(take.tip[hold] - take.target[hold], axis=1).max(), 0.01, name)
            # Spread over the range, not a few fixed values (30 single and 2 x 6 pair targets).
            self.assertEqual(len(seen), 30 + 2 * 6)
            self.assertGreater(len({round(v, 3) for v in seen}), 35)
            self.assertLess(min(seen), lo + 0.25 * (hi - lo))
            self.assertGreater(max(seen), hi - 0.25 * (hi - lo))

    def test_azimuths_and_heights_are_the_grids(self):
        grid = {(round(float(np.degrees(np.arctan2(t[0], t[2]))), 3), round(float(t[1]), 6))
                for t in g.single_targets(True)}
        for _, take in self.takes(1.70):
            if take.touching:
                for t in np.array(take.extra['targets'].split(), float).reshape(-1, 3):
                    key = (round(float(np.degrees(np.arctan2(t[0], t[2]))), 1), round(float(t[1]), 4))
                    self.assertIn(key, {(round(a, 1), round(h, 4)) for a, h in grid})

    def test_same_seed_same_takes_other_seed_other_distances(self):
        a, b, c = self.takes(seed=1), self.takes(seed=1), self.takes(seed=2)
        for (na, ta), (nb, tb) in zip(a, b):
            self.assertEqual(na, nb)
            np.testing.assert_array_equal(ta.tip, tb.tip)
            np.testing.assert_array_equal(ta.target, tb.target)
        touch = [i for i, (_, t) in enumerate(a) if t.touching]
        self.assertTrue(any(a[i][1].extra['targets'] != c[i][1].extra['targets'] for i in touch))

    def test_default_and_pointing_unchanged(self):
        old = g.person_takes('train-x', 1.40, g.TRAINING_STYLE, 1, 1, 6)
        new = self.takes(1.40)
        self.assertEqual([n for n, _ in old], [n for n, _ in new])
        dist = set()
        for (_, to), (_, tn) in zip(old, new):
            if not to.touching:
                np.testing.assert_array_equal(to.tip, tn.tip)     # pointing: not a bit changed
            else:
                dist |= {round(self.horizontal(t), 3)
                         for t in np.array(to.extra['targets'].split(), float).reshape(-1, 3)}
        self.assertEqual(dist, {0.4, 0.45, 0.5})                 # the fixed grids without the option

    def test_test_people_keep_the_fixed_grids(self):
        """main() passes the range to training people only: a test person generated with
        --touch-distances is byte for byte the one without."""
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            for sub, extra in (('a', []), ('b', ['--touch-distances', '0.30,0.60'])):
                with contextlib.redirect_stdout(io.StringIO()):
                    g.main(['--out', os.path.join(d, sub), '--seed', '1', '--repeats', '1', '--two-cases', '2',
                            '--extra-two-cases', '2'] + extra)
            names = sorted(os.listdir(os.path.join(d, 'a', 'test', 'test-161')))
            self.assertEqual(len(names), 27 + 30 + 2 * g.TEST_TWO_TARGET_CASES)   # pointing grid, touching grid, pairs
            for n in names:
                with open(os.path.join(d, 'a', 'test', 'test-161', n), 'rb') as fa, \
                        open(os.path.join(d, 'b', 'test', 'test-161', n), 'rb') as fb:
                    self.assertEqual(fa.read(), fb.read(), n)
            a = sorted(os.listdir(os.path.join(d, 'a', 'train', 'train-170')))
            differ = 0
            for n in a:
                with open(os.path.join(d, 'a', 'train', 'train-170', n), 'rb') as fa, \
                        open(os.path.join(d, 'b', 'train', 'train-170', n), 'rb') as fb:
                    differ += fa.read() != fb.read()
            self.assertEqual(differ, 30 + 2)                     # every touching take, nothing else

    def test_range_argument(self):
        self.assertEqual(g.distance_range_arg('0.30,0.60'), (0.30, 0.60))
        for bad in ('0.3', '0.6,0.3', '0.1,0.5', '0.40,0.44', 'a,b'):
            with self.assertRaises(Exception):
                g.distance_range_arg(bad)


if __name__ == '__main__':
    unittest.main()
