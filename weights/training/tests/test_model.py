import json
import os
import unittest

import numpy as np
import torch

from tests import helpers
import features as F
import generator as g
import pairing as P
from body import Body
from model import DeixisNet, MlpBaseline, count_parameters, make_model


class Features(unittest.TestCase):
    def test_analytic_angles(self):
        az, el = np.radians(30.0), np.radians(20.0)
        target = 1.5 * np.array([np.sin(az) * np.cos(el), np.sin(el), np.cos(az) * np.cos(el)])
        head, fwd = np.zeros(3), np.array([0.0, 0.0, 1.0])
        tip = 0.6 * F.normalize(target)               # fingertip on the eye-target ray
        r = F.input_rows(head, fwd, tip, target, 1.0)
        # T right of F: (T x F).y = -Tx < 0, so a0 = -30 deg; T above F: (T x F).x = Ty > 0.
        self.assertAlmostEqual(np.degrees(r[0]), -30.0, places=9)
        vertical = np.degrees(np.arctan2(target[1], target[2]))
        self.assertAlmostEqual(np.degrees(r[1]), vertical, places=9)
        self.assertAlmostEqual(r[2], 0.0, places=9)      # T and I coincide
        self.assertAlmostEqual(r[3], 0.0, places=9)
        self.assertAlmostEqual(np.degrees(r[6]), 60.0, places=9)   # acos(Ph T . +x)
        self.assertAlmostEqual(np.degrees(r[10]), 90.0, places=9)
        self.assertAlmostEqual(np.degrees(r[11]), 90.0, places=9)  # acos(Ps F . -y)
        self.assertAlmostEqual(np.degrees(r[13]), 90.0 - vertical, places=9)  # +y for phi
        self.assertAlmostEqual(r[14], 1.0)                         # d capped at 1 m

    def test_zero_projection_is_not_nan(self):
        r = F.input_rows(np.zeros(3), np.array([0.0, 0.0, 1.0]), np.array([0.0, -0.5, 0.0]),
                         np.array([0.0, 0.0, 0.3]), 1.0)
        self.assertFalse(np.isnan(r).any())
        self.assertAlmostEqual(r[8], np.pi / 2)       # Ph of a vertical vector is zero
        self.assertAlmostEqual(r[14], 0.3)

    def test_6d_round_trip_and_quaternions(self):
        rng = np.random.default_rng(0)
        q = F.normalize(rng.normal(size=(50, 4)))
        m = F.quat_to_matrix(q)
        np.testing.assert_allclose(F.matrix_from_6d(F.matrix_to_6d(m)), m, atol=1e-12)
        q2 = F.matrix_to_quat(m)
        np.testing.assert_allclose(np.abs(np.sum(q * q2, axis=1)), 1.0, atol=1e-12)

    def test_avatar_row_from_ground_truth_output_matches_take(self):
        t = g.generate_take(Body(1.70), g.TRAINING_STYLE, 'touch_one', [g.cylinder_point(35, -0.3, 0.4)],
                            np.random.default_rng(2))
        y = P.take_outputs(t)
        rows = F.avatar_row_from_output(y, t.target, 1.0)
        np.testing.assert_allclose(rows, P.take_rows(t), atol=1e-9)
        np.testing.assert_allclose(F.tip_from_output(y), t.tip, atol=1e-12)


class Network(unittest.TestCase):
    def test_sizes(self):
        self.assertEqual(count_parameters(DeixisNet()), 10528)      # 42,112 bytes as float32
        mlp = count_parameters(MlpBaseline())
        self.assertLessEqual(mlp, 10528)
        self.assertGreater(mlp, 10528 * 0.97)

    def test_posrot_sizes(self):
        # Section 5.1.1: the angle encoder reads 21 pos-rot numbers (9 more inputs x 16 x 6 experts).
        moe = make_model('moe', 'posrot')
        self.assertEqual(count_parameters(moe), 10528 + 9 * 16 * 6)
        mlp = count_parameters(make_model('mlp', 'posrot'))
        self.assertLessEqual(mlp, count_parameters(moe))
        self.assertGreater(mlp, count_parameters(moe) * 0.97)
        w = torch.zeros(3, 20, 25)
        self.assertEqual(tuple(moe.eval()(w, w).shape), (3, 21))
        with self.assertRaises(ValueError):
            make_model('moe', 'quaternions')

    def test_batch_of_windows_equals_one_by_one(self):
        torch.manual_seed(0)
        m = DeixisNet().eval()
        u, a = torch.randn(6, 20, 16), torch.randn(6, 20, 16)
        with torch.no_grad():
            whole = m(u, a)
            single = torch.cat([m(u[i:i + 1], a[i:i + 1]) for i in range(6)])
        torch.testing.assert_close(whole, single, atol=1e-6, rtol=0)

    def test_matches_official_reference(self):
        pt = os.path.join(helpers.OFFICIAL, 'ismar2023-right.pt')
        ref = os.path.join(helpers.OFFICIAL, 'ismar2023-right.reference.json')
        if not (os.path.exists(pt) and os.path.exists(ref)):
            self.skipTest(f'official checkpoint not found in {helpers.OFFICIAL}')
        m = DeixisNet()
        m.load_state_dict(torch.load(pt, map_location='cpu'))
        m.eval()
        with open(ref) as f:
            cases = json.load(f)['cases']
        self.assertEqual(len(cases), 48)
        local = torch.tensor([c['local'] for c in cases])
        remote = torch.tensor([c['remote'] for c in cases])
        want = torch.tensor([c['output'] for c in cases])
        with torch.no_grad():
            got = m(local, remote)
        self.assertLessEqual((got - want).abs().max().item(), 1e-5)


# naturalness.py's tests run in this ctest entry (training_model), keeping the suite's list as it is.
from tests.test_naturalness_parts import Clips, FrechetDistance  # noqa: E402,F401


if __name__ == '__main__':
    unittest.main()

