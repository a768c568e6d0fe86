#!/usr/bin/python3
"""ONNX exports of the official network for the ONNX Runtime peer (bench/README.md, "ONNX Runtime").

    /usr/bin/python3 bench/export_onnx.py STATE_DICT.pt --reference REFERENCE.json --out-dir DIR

Writes two models into DIR (a temporary directory of run_comparison.sh; the
official checkpoint may not be redistributed, so nothing converted from it is
kept):

- official.onnx: a straightforward torch.onnx.export of the official module
  layout (bench/pytorch_baseline.py's DeixisNet: gating, angle_encoder,
  motion_decoder, gru; experts blended by weights, the two windows one after
  the other), as a user would export the published model.
- rewrite.onnx: the fastest export-friendly form we found of the same
  network, with fewer and larger nodes (ORT's cost at this size is per node):
  eval batch-norm folded into the first expert layer (scale into W0 and b0,
  the shift into b0 through sum_e g_e = 1); each expert layer as one MatMul
  with the experts' weights side by side and one batched MatMul of the gate
  with the per-expert products; both windows as one batch of two through the
  gating GRU and AngleNet's first layer; AngleNet's second layer on the
  user + avatar sum (it is linear: one [20, 96] x [96, 16] product).

Both are checked against every reference window in PyTorch before export
(max abs error <= 1e-5, else exit 1); bench/ort_window_forward checks the ONNX
files again under ONNX Runtime before timing. Inputs: user [1, 20, 16],
avatar [1, 20, 16] (float32); output y [1, 21]. Needs only python3-torch
(torch.onnx.export in torch 1.13 does not need the onnx package).
"""
import argparse
import json
import os
import sys

import warnings

import torch
from torch import nn
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pytorch_baseline as pb  # noqa: E402  (the official layout, loaded strictly)

OPSET = 17
E, N, LATENT = pb.N_EXPERTS, pb.WINDOW, pb.LATENT


def folded_experts(experts):
    """(W0cat [In, E*H], b0cat [E*H], W1cat [E*H, Out], B1 [E, Out]) with the
    eval batch-norm folded in: BN(sum_e g_e (x W0_e + b0_e)) equals
    sum_e g_e (x (W0_e s) + (b0_e s + t)) when sum_e g_e = 1 (a softmax),
    s = gamma / sqrt(var + eps), t = beta - mean s."""
    bn = experts.bn
    s = bn.weight / torch.sqrt(bn.running_var + bn.eps)
    t = bn.bias - bn.running_mean * s
    w0 = experts.w_l1 * s  # [E, In, H]
    b0 = experts.b_l1 * s + t  # [E, H]
    w0cat = w0.permute(1, 0, 2).reshape(w0.shape[1], -1)  # column e*H + j = expert e, unit j
    w1cat = experts.w_l2.reshape(-1, experts.w_l2.shape[2])  # row e*H + j
    return w0cat.contiguous(), b0.reshape(-1).contiguous(), w1cat.contiguous(), experts.b_l2.clone()


class RewriteNet(nn.Module):
    """The same function as DeixisNet, in fewer, larger ONNX nodes (module docstring).

    Sequence-major throughout ([frame, window, ...]), so the ONNX GRUs take
    their input without a transpose. `blend` is how a gate meets the
    per-expert products: "matmul" (one batched [1, E] x [E, H] MatMul per
    frame) or "mulsum" (a broadcast Mul and a ReduceSum over the experts)."""

    def __init__(self, official, blend):
        super().__init__()
        self.blend_matmul = blend == "matmul"
        self.gating = nn.GRU(16, E, num_layers=2)  # all 16 row inputs; zero weights outside theta, phi, d
        with torch.no_grad():
            for name, t in official.gating_network.gru.named_parameters():
                if name == "weight_ih_l0":
                    t = torch.cat([torch.zeros(3 * E, 12), t, torch.zeros(3 * E, 1)], dim=1)
                getattr(self.gating, name).copy_(t)
        self.gru = nn.GRU(LATENT, LATENT, num_layers=2)  # sequence-major; the official one is batch-first
        self.gru.load_state_dict(official.gru.state_dict())
        a_w0, a_b0, a_w1, a_b1 = folded_experts(official.angle_encoder)
        self.register_buffer("a_w0", torch.cat([a_w0, torch.zeros(4, E * LATENT)]).detach())  # rows 12..15 zero
        self.register_buffer("a_b0", a_b0.detach())
        # Second layer as h [.., 16] x [16, E*16]: expert e's W1 in columns e*16 ..
        self.register_buffer("a_w1", official.angle_encoder.w_l2.permute(1, 0, 2).reshape(LATENT, -1).detach().clone())
        self.register_buffer("a_b1", a_b1.reshape(-1).detach())
        m_w0, m_b0, _, m_b1 = folded_experts(official.motion_decoder)
        self.register_buffer("m_w0", m_w0.detach())
        self.register_buffer("m_b0", m_b0.detach())
        self.register_buffer("m_w1", official.motion_decoder.w_l2.permute(1, 0, 2).reshape(LATENT, -1).detach().clone())
        self.register_buffer("m_b1", m_b1.reshape(-1).detach())

    def _blend(self, gate, products, width):
        """sum_e gate[.., e] products[.., e, :]; gate [.., E], products [.., E * width]."""
        p = products.reshape(products.shape[:-1] + (E, width))
        if self.blend_matmul:
            return (gate.unsqueeze(-2) @ p).squeeze(-2)
        return (gate.unsqueeze(-1) * p).sum(dim=-2)

    def forward(self, user, avatar):
        both = torch.cat([user, avatar], dim=0).transpose(0, 1)  # [N, 2, 16]: frame, window
        g, _ = self.gating(both)
        gate = torch.softmax(g, dim=-1)  # [N, 2, E]
        h = F.elu(self._blend(gate, both @ self.a_w0 + self.a_b0, LATENT))  # [N, 2, 16]
        z = self._blend(gate, h @ self.a_w1 + self.a_b1, LATENT)  # [N, 2, 16]
        _, h_n = self.gru(z.sum(dim=1, keepdim=True))  # z_user + z_avatar, [N, 1, 16]
        m_in = torch.cat([h_n[-1], avatar[:, -1, 15:16]], dim=-1)  # [1, 17]
        gm = gate[-1, 1:]  # [1, E], the avatar's last expert weights
        hm = F.elu(self._blend(gm, m_in @ self.m_w0 + self.m_b0, LATENT))
        return self._blend(gm, hm @ self.m_w1 + self.m_b1, pb.N_OUT)


def _gru_layers(gru):
    """Single-layer sequence-major copies of a 2-layer GRU (each exports as one
    ONNX GRU node, and the last one's final state is its own output)."""
    layers = []
    for k in range(2):
        g = nn.GRU(gru.input_size if k == 0 else gru.hidden_size, gru.hidden_size)
        with torch.no_grad():
            for name in ("weight_ih", "weight_hh", "bias_ih", "bias_hh"):
                getattr(g, name + "_l0").copy_(getattr(gru, f"{name}_l{k}"))
        layers.append(g)
    return nn.ModuleList(layers)


class RewriteSumNet(nn.Module):
    """Only 2-D products and element-wise nodes: the gated blend
    sum_e g_e p_e (p_e = expert e's product) is ((g R) * p) S, with R [E, E*H]
    repeating each gate H times and S [E*H, H] summing the experts' blocks;
    the S after AngleNet's second layer is folded into the recurrent GRU's
    input weights (W_ih S^T), so its input is the 96-wide gated product,
    summed over the two windows."""

    def __init__(self, official):
        super().__init__()
        ref = RewriteNet(official, "matmul")
        self.gating = _gru_layers(ref.gating)
        rec = _gru_layers(ref.gru)
        eye = torch.eye(LATENT)
        s16 = torch.cat([eye] * E)  # [96, 16]
        with torch.no_grad():
            w = rec[0].weight_ih_l0  # [48, 16] -> [48, 96]
            wide = nn.GRU(E * LATENT, LATENT)
            wide.weight_ih_l0.copy_(w @ s16.t())
            for name in ("weight_hh_l0", "bias_ih_l0", "bias_hh_l0"):
                getattr(wide, name).copy_(getattr(rec[0], name))
        self.rec0, self.rec1 = wide, rec[1]
        self.register_buffer("r16", torch.repeat_interleave(torch.eye(E), LATENT, dim=1))  # [6, 96]
        self.register_buffer("r21", torch.repeat_interleave(torch.eye(E), pb.N_OUT, dim=1))  # [6, 126]
        self.register_buffer("s16", s16)
        self.register_buffer("s21", torch.cat([torch.eye(pb.N_OUT)] * E))  # [126, 21]
        for k in ("a_w0", "a_b0", "a_w1", "a_b1", "m_w0", "m_b0", "m_w1", "m_b1"):
            self.register_buffer(k, getattr(ref, k).clone())

    def forward(self, user, avatar):
        both = torch.cat([user, avatar], dim=0).transpose(0, 1)  # [N, 2, 16]
        g0, _ = self.gating[0](both)
        g1, _ = self.gating[1](g0)
        gr = torch.softmax(g1, dim=-1) @ self.r16  # [N, 2, 96]: each gate repeated per unit
        h = F.elu(((both @ self.a_w0 + self.a_b0) * gr) @ self.s16)  # [N, 2, 16]
        u = ((h @ self.a_w1 + self.a_b1) * gr).sum(dim=1, keepdim=True)  # [N, 1, 96]
        c0, _ = self.rec0(u)
        _, c = self.rec1(c0)  # [1, 1, 16]
        m_in = torch.cat([c[0], avatar[:, -1, 15:16]], dim=-1)  # [1, 17]
        gm = gr[-1, 1:]  # [1, 96], the avatar's last expert weights, repeated
        hm = F.elu(((m_in @ self.m_w0 + self.m_b0) * gm) @ self.s16)
        gm21 = gm[:, ::LATENT] @ self.r21  # [1, 126]
        return ((hm @ self.m_w1 + self.m_b1) * gm21) @ self.s21


def export(model, example, path):
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the exporter's notes on GRU batch sizes and constant shapes
        torch.onnx.export(model, example, path, input_names=["user", "avatar"], output_names=["y"],
                          opset_version=OPSET, do_constant_folding=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("state_dict")
    ap.add_argument("--reference", required=True)
    ap.add_argument("--out-dir", required=True)
    args = ap.parse_args()
    torch.set_num_threads(1)
    with open(args.reference) as f:
        ref = json.load(f)
    cases = [(torch.tensor([c["local"]], dtype=torch.float32), torch.tensor([c["remote"]], dtype=torch.float32),
              torch.tensor([c["output"]], dtype=torch.float32)) for c in ref["cases"]]
    if not cases or cases[0][0].shape != (1, N, 16):
        sys.exit("export_onnx: the reference has no 20x16 windows")

    official = pb.load_model(args.state_dict, "weights", stacked=False)
    example = (cases[0][0].clone(), cases[0][1].clone())
    os.makedirs(args.out_dir, exist_ok=True)
    models = [("official", official)] + [(f"rewrite_{b}", RewriteNet(official, b).eval()) for b in ("matmul", "mulsum")]
    models.append(("rewrite_sum", RewriteSumNet(official).eval()))
    for name, model in models:
        err = pb.check(model, cases, name)  # exits non-zero beyond 1e-5
        path = os.path.join(args.out_dir, name + ".onnx")
        export(model, example, path)
        print(f"export_onnx: {path}: max abs error vs reference in PyTorch {err:.2g} "
              f"({len(cases)} windows)", file=sys.stderr)


if __name__ == "__main__":
    main()
