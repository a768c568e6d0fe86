import math
import os
import tempfile
import unittest

import numpy as np

from tests import helpers  # noqa: F401  (puts the training folder on sys.path)
import generator
import takes
from body import Body


def sample_take():
    rng = np.random.default_rng(5)
    return generator.generate_take(Body(1.70), generator.TRAINING_STYLE, 'point_two',
                                   [generator.cylinder_point(-35, 0.5, 1.5),
                                    generator.cylinder_point(35, 0.0, 1.5)], rng, person='p')


class TakeFormat(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.dir.name, 'take.csv')

    def tearDown(self):
        self.dir.cleanup()

    def test_round_trip(self):
        t = sample_take()
        takes.write_take(t, self.path)
        r = takes.read_take(self.path)
        self.assertEqual((r.person, r.category), (t.person, t.category))
        self.assertAlmostEqual(r.height_m, t.height_m, places=6)
        np.testing.assert_array_equal(r.state, t.state)
        for name in ('head_pos', 'head_quat', 'hand_pos', 'hand_quat', 'tip', 'target'):
            np.testing.assert_allclose(getattr(r, name), getattr(t, name), atol=1e-6, err_msg=name)
        self.assertEqual(r.extra['targets'], t.extra['targets'])
        # A second write of what was read is byte-identical.
        again = os.path.join(self.dir.name, 'again.csv')
        takes.write_take(r, again)
        with open(self.path) as a, open(again) as b:
            self.assertEqual(a.read(), b.read())
        self.assertEqual(sorted(os.listdir(self.dir.name)), ['again.csv', 'take.csv'])

    def _lines(self):
        """The file's lines; self.h is the index of the column header row."""
        takes.write_take(sample_take(), self.path)
        with open(self.path) as f:
            lines = f.read().split('\n')
        self.h = next(i for i, line in enumerate(lines) if line.startswith('frame,'))
        return lines

    def _expect(self, lines, line_no, words):
        with open(self.path, 'w') as f:
            f.write('\n'.join(lines))
        with self.assertRaises(takes.TakeError) as cm:
            takes.read_take(self.path)
        msg = str(cm.exception)
        self.assertIn(f'{self.path}:{line_no}:' if line_no else self.path, msg)
        for w in words:
            self.assertIn(w, msg)

    def test_nan_is_named(self):
        lines = self._lines()
        header = lines[self.h].split(',')
        k = self.h + 5
        cells = lines[k].split(',')
        cells[header.index('tip_py')] = 'nan'
        lines[k] = ','.join(cells)
        self._expect(lines, k + 1, ['tip_py', 'not finite'])

    def test_truncated_file(self):
        lines = self._lines()
        k = self.h + 14
        lines[k] = lines[k][: len(lines[k]) // 2]
        self._expect(lines[:k + 1], k + 1, ['expected', 'fields'])

    def test_bad_state_and_sequence(self):
        lines = self._lines()
        bad = list(lines)
        k = self.h + 2
        bad[k] = bad[k].replace('Idle', 'Sleep')
        self._expect(bad, k + 1, ['Sleep'])
        skipped = lines[:k] + lines[k + 1:]
        self._expect(skipped, k + 1, ['out of sequence'])

    def test_bad_header(self):
        lines = self._lines()
        self._expect(['garbage'] + lines[1:], 1, ['deixis-take'])
        self._expect([lines[0]] + lines[2:], self.h - 1, ['person'])
        cat = list(lines)
        cat[3] = '# category: waving'
        self._expect(cat, 4, ['waving'])
        tall = list(lines)
        tall[2] = '# height_m: nan'
        self._expect(tall, 3, ['height_m'])
        cols = list(lines)
        cols[self.h] = cols[self.h].replace('target_z', 'target_w')
        self._expect(cols, self.h + 1, ['target_z'])

    def test_quaternion_norm_checked(self):
        lines = self._lines()
        header = lines[self.h].split(',')
        k = self.h + 7
        cells = lines[k].split(',')
        cells[header.index('hand_qw')] = '3.0'
        lines[k] = ','.join(cells)
        self._expect(lines, k + 1, ['hand quaternion'])

    def test_not_text_and_missing(self):
        with open(self.path, 'wb') as f:
            f.write(b'\xff\xfe\x00binary')
        with self.assertRaises(takes.TakeError) as cm:
            takes.read_take(self.path)
        self.assertIn('UTF-8', str(cm.exception))
        with self.assertRaises(takes.TakeError):
            takes.read_take(os.path.join(self.dir.name, 'absent.csv'))
        with open(self.path, 'w') as f:
            f.write('')
        with self.assertRaises(takes.TakeError):
            takes.read_take(self.path)

    def test_completion_frames(self):
        t = sample_take()
        cs = takes.completion_frames(t)
        self.assertEqual(len(cs), 2)
        hold = takes.STATES.index('Hold')
        for f in cs:
            self.assertEqual(t.state[f], hold)
            self.assertNotEqual(t.state[f - 1], hold)
        self.assertTrue(math.isclose(t.n_frames / takes.FPS, t.n_frames / 30.0))


if __name__ == '__main__':
    unittest.main()


class SessionConverter(unittest.TestCase):
    def test_session_round_trip(self):
        import convert_session
        import session_csv as evaluate
        take = sample_take()
        with tempfile.TemporaryDirectory() as d:
            session = os.path.join(d, 'session.csv')
            evaluate.write_session(session, take, take.target)
            got = convert_session.convert(session, 1.70, False, root=evaluate.USER_ROOT)
        self.assertEqual(got.category, 'point_two')
        for name in ('head_pos', 'hand_pos', 'tip', 'target'):
            np.testing.assert_allclose(getattr(got, name), getattr(take, name), atol=1e-6, err_msg=name)
        dots = np.abs(np.sum(got.head_quat * take.head_quat, axis=1))
        np.testing.assert_allclose(dots, 1.0, atol=1e-6)
        # Estimated Hold labels cover the true completion states.
        hold = takes.STATES.index('Hold')
        for f in takes.completion_frames(take):
            self.assertTrue(np.any(got.state[f:f + 6] == hold))
        self.assertEqual(len(takes.completion_frames(got)), 2)

    def test_bad_session_is_named(self):
        import convert_session
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, 's.csv')
            with open(path, 'w') as f:
                f.write('time,head_px\n0,1\n')
            with self.assertRaises(takes.TakeError) as cm:
                convert_session.convert(path, 1.7, False)
            self.assertIn(f'{path}:1:', str(cm.exception))
