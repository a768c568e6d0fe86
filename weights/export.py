#!/usr/bin/env python3
"""Export a PyTorch state dict of the deictic retargeting network to the
deixis weight formats (weights/README.md).

    python3 weights/export.py STATE_DICT.pt --json OUT.json --bin OUT.bin [--handedness right|left]

The state dict must use the official tensor names (gating_network.gru.*,
angle_encoder.*, motion_decoder.*, gru.*). Every tensor is checked by name
and shape; batch-norm `num_batches_tracked` counters are dropped (eval mode
does not use them); anything else unknown is an error. Outputs are written to
a temporary name and renamed, so a failure leaves no partial file.
"""
import argparse
import json
import math
import os
import struct
import sys
import zlib

FORMAT_NAME = "deixis-weights"
FORMAT_VERSION = 1
MAGIC = b"DXWT\r\n\x1a\n"
ARCHITECTURE = [("experts", 6), ("window_frames", 20), ("angle_inputs", 12), ("target_inputs", 3),
                ("gating_hidden", 6), ("latent", 16), ("motion_inputs", 17), ("outputs", 21), ("gru_layers", 2)]
PARAMETER_COUNT = 10528


def _gru(prefix, inputs, hidden):
    out = []
    for layer, width in ((0, inputs), (1, hidden)):
        out += [(f"{prefix}.weight_ih_l{layer}", [3 * hidden, width], True),
                (f"{prefix}.weight_hh_l{layer}", [3 * hidden, hidden], True),
                (f"{prefix}.bias_ih_l{layer}", [3 * hidden], True),
                (f"{prefix}.bias_hh_l{layer}", [3 * hidden], True)]
    return out


def _moe(prefix, inputs, hidden, outputs):
    return [(f"{prefix}.w_l1", [6, inputs, hidden], True), (f"{prefix}.b_l1", [6, hidden], True),
            (f"{prefix}.w_l2", [6, hidden, outputs], True), (f"{prefix}.b_l2", [6, outputs], True),
            (f"{prefix}.bn.weight", [hidden], True), (f"{prefix}.bn.bias", [hidden], True),
            (f"{prefix}.bn.running_mean", [hidden], False), (f"{prefix}.bn.running_var", [hidden], False)]


# Canonical order of the files (the C++ table in tensor_layout.hpp matches it).
TENSORS = (_gru("gating_network.gru", 3, 6) + _moe("angle_encoder", 12, 16, 16)
           + _moe("motion_decoder", 17, 16, 21) + _gru("gru", 16, 16))


class ExportError(Exception):
    pass


def _prod(shape):
    n = 1
    for d in shape:
        n *= d
    return n


def checked_tensors(state, source):
    """Returns [(name, shape, flat float list)] in canonical order."""
    known = {name for name, _, _ in TENSORS}
    for key in state:
        if key.endswith("num_batches_tracked"):
            continue
        if key not in known:
            raise ExportError(f"{source}: unknown tensor '{key}' (not part of this network)")
    out = []
    learnable = 0
    for name, shape, is_param in TENSORS:
        if name not in state:
            raise ExportError(f"{source}: tensor '{name}' is missing")
        t = state[name]
        got = list(t.shape)
        if got != shape:
            raise ExportError(f"{source}: tensor '{name}' has shape {got}, expected {shape}")
        values = [float(v) for v in t.detach().to("cpu").float().reshape(-1).tolist()]
        for k, v in enumerate(values):
            if not math.isfinite(v):
                raise ExportError(f"{source}: tensor '{name}' value {k} is not finite")
        if name.endswith("running_var") and min(values) < 0:
            raise ExportError(f"{source}: tensor '{name}' has a negative value")
        if is_param:
            learnable += _prod(shape)
        out.append((name, shape, values))
    if learnable != PARAMETER_COUNT:
        raise ExportError(f"{source}: {learnable} parameters, the network has {PARAMETER_COUNT}")
    return out


def json_text(tensors, handedness, about=None):
    doc = {"format": FORMAT_NAME, "version": FORMAT_VERSION, "handedness": handedness,
           "architecture": dict(ARCHITECTURE), "parameter_count": PARAMETER_COUNT}
    if about:
        doc["about"] = about
    lines = [json.dumps(doc, indent=2)[:-2] + ",\n  \"tensors\": ["]
    rows = []
    for name, shape, values in tensors:
        # repr of the float32 value widened to double reads back bit for bit.
        data = ", ".join(f"{struct.unpack('<f', struct.pack('<f', v))[0]:.9g}" for v in values)
        rows.append(f'    {{"name": "{name}", "shape": {json.dumps(shape)}, "data": [{data}]}}')
    lines.append(",\n".join(rows))
    lines.append("  ]\n}\n")
    return "\n".join(lines)


def binary_image(tensors, handedness):
    out = bytearray(MAGIC)
    out += struct.pack("<I", FORMAT_VERSION)
    out += struct.pack("<I", 0 if handedness == "right" else 1)
    for _, value in ARCHITECTURE:
        out += struct.pack("<I", value)
    out += struct.pack("<I", len(tensors))
    for name, shape, values in tensors:
        encoded = name.encode("ascii")
        out += struct.pack("<H", len(encoded)) + encoded + struct.pack("<B", len(shape))
        out += struct.pack(f"<{len(shape)}I", *shape)
        out += struct.pack(f"<{len(values)}f", *values)
    out += struct.pack("<I", zlib.crc32(bytes(out)) & 0xFFFFFFFF)
    return bytes(out)


def write_atomically(path, data):
    tmp = path + ".partial"
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise ExportError(f"{path}: cannot write ({e.strerror})")


def load_state_dict(path):
    import torch  # Debian's python3-torch; imported late so --help works without it
    try:
        try:
            state = torch.load(path, map_location="cpu", weights_only=True)
        except TypeError:  # torch < 1.13 has no weights_only
            state = torch.load(path, map_location="cpu")
    except Exception as e:  # torch raises many kinds for a bad file
        raise ExportError(f"{path}: not a readable PyTorch state dict ({type(e).__name__}: {e})")
    if isinstance(state, dict) and "state_dict" in state and isinstance(state["state_dict"], dict):
        state = state["state_dict"]
    if not isinstance(state, dict):
        raise ExportError(f"{path}: holds a {type(state).__name__}, not a state dict")
    return state


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("state_dict", help="PyTorch state dict (.pt) with the official tensor names")
    p.add_argument("--json", help="write the JSON format here")
    p.add_argument("--bin", help="write the binary format here")
    p.add_argument("--handedness", choices=["right", "left"], default="right",
                   help="the hand the model was trained for (default right)")
    p.add_argument("--about", help="free text stored in the JSON file (provenance)")
    args = p.parse_args(argv)
    if not args.json and not args.bin:
        p.error("give --json OUT.json, --bin OUT.bin, or both")
    try:
        tensors = checked_tensors(load_state_dict(args.state_dict), args.state_dict)
        if args.json:
            write_atomically(args.json, json_text(tensors, args.handedness, args.about).encode("utf-8"))
        if args.bin:
            write_atomically(args.bin, binary_image(tensors, args.handedness))
    except ExportError as e:
        print(f"export.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
