import os
import re
import unittest

from tests import helpers

BIN = os.path.join(helpers.REPO, 'weights', 'deixis-default.bin')
HPP = os.path.join(helpers.REPO, 'weights', 'default_weights_data.hpp')


def header_bytes(text):
    """The byte array of the generated header, from its integer literals."""
    start = text.index('{', text.index('[')) + 1
    end = text.index('}', start)
    body = re.sub(r'//[^\n]*', '', text[start:end])
    return bytes(int(tok, 0) for tok in re.findall(r'0[xX][0-9a-fA-F]+|\d+', body))


class EmbeddedDefault(unittest.TestCase):
    def test_header_bytes_equal_shipped_binary(self):
        for p in (BIN, HPP):
            if not os.path.exists(p):
                self.skipTest(f'{p} not generated yet')
        with open(BIN, 'rb') as f:
            want = f.read()
        with open(HPP) as f:
            got = header_bytes(f.read())
        self.assertGreater(len(want), 42112)
        self.assertEqual(len(got), len(want))
        self.assertEqual(got, want)


if __name__ == '__main__':
    unittest.main()
