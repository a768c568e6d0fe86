#!/usr/bin/python3
"""PyTorch baseline for bench_engine's BM_WindowForward (bench/README.md, "## Engine").

    /usr/bin/python3 bench/pytorch_baseline.py STATE_DICT.pt --reference REFERENCE.json
        [--repetitions 3000] [--warmup 300]

A self-contained PyTorch implementation of the ISMAR 2023 network as
shared/docs/model-and-features.md describes it, with the official module
layout and tensor names (gating_network.gru, angle_encoder, motion_decoder,
gru). It loads the state dict strictly, checks every reference window's
output to 1e-5 (max abs) and exits non-zero otherwise, then times one window
forward (user window + avatar window -> y, batch 1) fairly:
torch.set_num_threads(1), torch.inference_mode(), eval mode, warmed up,
median of many single calls in microseconds (wall clock; the thread's CPU
time per call is reported too).

Eight formulations are timed: the gated expert layers as "blend weights" (mix
the experts' W and b per frame, then multiply, as MANN-style code does) or
"blend outputs" (apply every expert, then mix); the two windows run through
the gating network and AngleNet one after the other (as the official module
layout reads) or "stacked" as one batch of two; each eager and TorchScript
(traced and frozen). All are checked against the reference. The
headline figure is the fastest of them, i.e. the comparison is as favourable
to PyTorch as we could make it. Prints human-readable lines on stderr and one
JSON line on stdout.
"""
import argparse
import json
import platform
import statistics
import sys
import time

import torch
from torch import nn
import torch.nn.functional as F

N_EXPERTS, WINDOW, N_ANGLE, LATENT, N_OUT = 6, 20, 12, 16, 21
TOLERANCE = 1e-5


class Experts(nn.Module):
    """Two gated expert layers: z = ELU(BN(x W0 + b0)) W1 + b1, W and b the
    gate-weighted sums of the experts' tensors (one shared BatchNorm, eval)."""

    def __init__(self, n_in, n_hidden, n_out, blend):
        super().__init__()
        self.w_l1 = nn.Parameter(torch.zeros(N_EXPERTS, n_in, n_hidden))
        self.b_l1 = nn.Parameter(torch.zeros(N_EXPERTS, n_hidden))
        self.w_l2 = nn.Parameter(torch.zeros(N_EXPERTS, n_hidden, n_out))
        self.b_l2 = nn.Parameter(torch.zeros(N_EXPERTS, n_out))
        self.bn = nn.BatchNorm1d(n_hidden)
        self.blend_weights = blend == "weights"

    def _layer(self, x, w, b, gate):
        # x [M, i], gate [M, e], w [e, i, o], b [e, o] -> [M, o]
        if self.blend_weights:
            wm = torch.einsum("me,eio->mio", gate, w)
            bm = gate @ b
            return torch.bmm(x.unsqueeze(1), wm).squeeze(1) + bm
        per_expert = torch.einsum("mi,eio->meo", x, w) + b
        return torch.einsum("meo,me->mo", per_expert, gate)

    def forward(self, x, gate):
        lead = x.shape[:-1]
        x = x.reshape(-1, x.shape[-1])
        gate = gate.reshape(-1, N_EXPERTS)
        h = F.elu(self.bn(self._layer(x, self.w_l1, self.b_l1, gate)))
        out = self._layer(h, self.w_l2, self.b_l2, gate)
        return out.reshape(lead + (out.shape[-1],))


class GatingNetwork(nn.Module):
    """Softmax of a 2-layer GRU(3 -> 6) over a window's target features."""

    def __init__(self):
        super().__init__()
        self.gru = nn.GRU(3, N_EXPERTS, num_layers=2, batch_first=True)

    def forward(self, targets):
        out, _ = self.gru(targets)
        return torch.softmax(out, dim=-1)


class DeixisNet(nn.Module):
    def __init__(self, blend, stacked=False):
        super().__init__()
        self.stacked = stacked
        self.gating_network = GatingNetwork()
        self.angle_encoder = Experts(N_ANGLE, LATENT, LATENT, blend)
        self.motion_decoder = Experts(LATENT + 1, LATENT, N_OUT, blend)
        self.gru = nn.GRU(LATENT, LATENT, num_layers=2, batch_first=True)

    def forward(self, user, avatar):
        """user, avatar: [B, 20, 16]; avatar one frame behind. Returns [B, 21]."""
        if self.stacked:  # both windows through gating and AngleNet as one batch of 2B
            both = torch.cat([user, avatar], dim=0)
            gate = self.gating_network(both[:, :, 12:15])
            z2 = self.angle_encoder(both[:, :, :12], gate)
            b = user.shape[0]
            rec, _ = self.gru(z2[:b] + z2[b:])
            motion_in = torch.cat([rec[:, -1], avatar[:, -1, 15:16]], dim=-1)
            return self.motion_decoder(motion_in, gate[b:, -1])
        gate_user = self.gating_network(user[:, :, 12:15])
        gate_avatar = self.gating_network(avatar[:, :, 12:15])
        z = self.angle_encoder(user[:, :, :12], gate_user) + self.angle_encoder(avatar[:, :, :12], gate_avatar)
        rec, _ = self.gru(z)
        motion_in = torch.cat([rec[:, -1], avatar[:, -1, 15:16]], dim=-1)
        return self.motion_decoder(motion_in, gate_avatar[:, -1])


def load_model(path, blend, stacked=False):
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except TypeError:
        state = torch.load(path, map_location="cpu")
    model = DeixisNet(blend, stacked)
    model.load_state_dict(state, strict=True)  # every name and shape, nothing left over
    return model.eval()


def check(fn, cases, label):
    worst = 0.0
    with torch.inference_mode():
        for user, avatar, expected in cases:
            y = fn(user, avatar)
            if y.shape != expected.shape or not torch.isfinite(y).all():
                sys.exit(f"pytorch_baseline: {label}: bad output shape {tuple(y.shape)} or non-finite values")
            worst = max(worst, (y - expected).abs().max().item())
    if worst > TOLERANCE:
        sys.exit(f"pytorch_baseline: {label}: FAILS the reference: max abs error {worst:.3g} > {TOLERANCE:g}")
    return worst


def time_calls(fn, cases, warmup, repetitions):
    """Per single call, microseconds: wall-clock (perf_counter) median, min and
    quartiles, and the median of this thread's CPU time (thread_time), which a
    busy machine's other processes do not inflate."""
    inputs = [(u, a) for u, a, _ in cases]
    wall, cpu = [], []
    clock, cpu_clock = time.perf_counter_ns, time.thread_time_ns
    with torch.inference_mode():
        for k in range(warmup):
            u, a = inputs[k % len(inputs)]
            fn(u, a)
        for k in range(repetitions):
            u, a = inputs[k % len(inputs)]
            c0 = cpu_clock()
            t0 = clock()
            fn(u, a)
            t1 = clock()
            c1 = cpu_clock()
            wall.append(t1 - t0)
            cpu.append(c1 - c0)
    q = statistics.quantiles(wall, n=4)
    return {"median_us": statistics.median(wall) / 1e3, "min_us": min(wall) / 1e3,
            "q1_us": q[0] / 1e3, "q3_us": q[2] / 1e3, "cpu_median_us": statistics.median(cpu) / 1e3}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("state_dict", help="official-named state dict (.pt)")
    ap.add_argument("--reference", required=True, help="*.reference.json with cases[i].local/.remote/.output")
    ap.add_argument("--repetitions", type=int, default=3000)
    ap.add_argument("--warmup", type=int, default=300)
    args = ap.parse_args()

    torch.set_num_threads(1)
    try:
        torch.set_num_interop_threads(1)
    except RuntimeError:
        pass
    torch.set_grad_enabled(False)

    with open(args.reference) as f:
        ref = json.load(f)
    cases = [(torch.tensor([c["local"]], dtype=torch.float32), torch.tensor([c["remote"]], dtype=torch.float32),
              torch.tensor([c["output"]], dtype=torch.float32)) for c in ref["cases"]]
    if not cases or cases[0][0].shape != (1, WINDOW, 16):
        sys.exit("pytorch_baseline: the reference has no 20x16 windows")

    variants = {}
    for stacked in (False, True):
        for blend in ("weights", "outputs"):
            name = f"blend_{blend}" + ("_stacked" if stacked else "")
            model = load_model(args.state_dict, blend, stacked)
            variants["eager_" + name] = (model, check(model, cases, "eager " + name))
            # TorchScript: traced and frozen (constants folded), every formulation.
            with torch.inference_mode(False), torch.no_grad():
                traced = torch.jit.freeze(torch.jit.trace(model, (cases[0][0].clone(), cases[0][1].clone())))
            variants["torchscript_" + name] = (traced, check(traced, cases, "torchscript " + name))

    results = {}
    for name, (fn, err) in variants.items():
        t = time_calls(fn, cases, args.warmup, args.repetitions)
        t["max_abs_error"] = err
        results[name] = t
        print(f"pytorch_baseline: {name:28s} median {t['median_us']:8.1f} us  (q1 {t['q1_us']:.1f}, "
              f"q3 {t['q3_us']:.1f}, min {t['min_us']:.1f}, cpu-time median {t['cpu_median_us']:.1f}; "
              f"max abs err vs reference {err:.2g})", file=sys.stderr)
    best = min(results, key=lambda k: results[k]["median_us"])
    print(json.dumps({
        "benchmark": "pytorch_window_forward",
        "median_us": round(results[best]["median_us"], 3),
        "cpu_median_us": round(min(r["cpu_median_us"] for r in results.values()), 3),
        "variant": best,
        "variants": {k: {m: round(v, 4) if m != "max_abs_error" else v for m, v in r.items()}
                     for k, r in results.items()},
        "reference_cases": len(cases), "tolerance": TOLERANCE,
        "repetitions": args.repetitions, "warmup": args.warmup, "batch": 1,
        "threads": torch.get_num_threads(), "torch": torch.__version__, "python": platform.python_version(),
    }))


if __name__ == "__main__":
    main()
