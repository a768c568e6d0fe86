"""weights/export.py on made-up state dicts: what it writes and what it refuses."""
import json
import os
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "weights"))
import export  # noqa: E402

import torch  # noqa: E402


def fake_state(seed=0):
    g = torch.Generator().manual_seed(seed)
    state = {}
    for name, shape, _ in export.TENSORS:
        t = torch.rand(shape, generator=g) - 0.5
        if name.endswith("running_var"):
            t = t.abs() + 0.1
        state[name] = t
    state["angle_encoder.bn.num_batches_tracked"] = torch.tensor(7)
    return state


class ExportTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.dir.cleanup()

    def path(self, name):
        return os.path.join(self.dir.name, name)

    def run_export(self, state, *args):
        pt = self.path("state.pt")
        torch.save(state, pt)
        return subprocess.run([sys.executable, os.path.join(SOURCE, "weights", "export.py"), pt, *args],
                              capture_output=True, text=True)

    def test_writes_both_formats_with_the_same_values(self):
        state = fake_state(1)
        r = self.run_export(state, "--json", self.path("m.json"), "--bin", self.path("m.bin"),
                            "--handedness", "left")
        self.assertEqual(r.returncode, 0, r.stderr)
        doc = json.load(open(self.path("m.json")))
        self.assertEqual(doc["format"], "deixis-weights")
        self.assertEqual(doc["handedness"], "left")
        self.assertEqual(doc["parameter_count"], 10528)
        self.assertEqual([t["name"] for t in doc["tensors"]], [n for n, _, _ in export.TENSORS])
        for t in doc["tensors"]:
            expected = state[t["name"]].reshape(-1).tolist()
            got = [struct.unpack("<f", struct.pack("<f", v))[0] for v in t["data"]]
            self.assertEqual(got, expected, t["name"])
        data = open(self.path("m.bin"), "rb").read()
        self.assertTrue(data.startswith(export.MAGIC))
        self.assertLess(len(data), 45 * 1024)
        self.assertEqual(zlib.crc32(data[:-4]) & 0xFFFFFFFF, int.from_bytes(data[-4:], "little"))
        self.assertEqual(struct.unpack("<I", data[12:16])[0], 1)  # left

    def check_refused(self, state, fragment):
        out = self.path("refused.bin")
        r = self.run_export(state, "--bin", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn(fragment, r.stderr)
        self.assertFalse(os.path.exists(out))
        self.assertFalse(os.path.exists(out + ".partial"))

    def test_refuses_what_is_not_this_network(self):
        s = fake_state()
        del s["gru.bias_hh_l1"]
        self.check_refused(s, "tensor 'gru.bias_hh_l1' is missing")
        s = fake_state()
        s["extra.weight"] = torch.zeros(3)
        self.check_refused(s, "unknown tensor 'extra.weight'")
        s = fake_state()
        s["angle_encoder.w_l1"] = torch.zeros(6, 12, 15)
        self.check_refused(s, "has shape [6, 12, 15], expected [6, 12, 16]")
        s = fake_state()
        s["motion_decoder.b_l2"][2, 3] = float("nan")
        self.check_refused(s, "'motion_decoder.b_l2' value 45 is not finite")
        s = fake_state()
        s["motion_decoder.bn.running_var"][0] = -1.0
        self.check_refused(s, "negative")

    def test_refuses_a_file_that_is_not_a_state_dict(self):
        bad = self.path("bad.pt")
        open(bad, "wb").write(b"not a pickle")
        r = subprocess.run([sys.executable, os.path.join(SOURCE, "weights", "export.py"), bad, "--bin",
                            self.path("x.bin")], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("not a readable PyTorch state dict", r.stderr)


if __name__ == "__main__":
    unittest.main()
