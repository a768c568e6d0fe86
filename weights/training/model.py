"""The deictic retargeting network in PyTorch, with the official tensor names.

Computes exactly what shared/docs/model-and-features.md specifies (checked
against the official reference windows by tests/test_model.py), so a state
dict trained here is what the C++ engine runs after weights/export.py.
"""
import torch
from torch import nn
import torch.nn.functional as F

N_EXPERTS = 6
WINDOW = 20
N_ANGLE = 12
LATENT = 16
N_OUT = 21


class MixtureLayerPair(nn.Module):
    """Two blended expert layers: z = ELU(BN(x W0 + b0)) W1 + b1 (eq. 2, 4).

    Blending the experts' outputs layer by layer equals blending their weights
    (the layers are linear in the weights), so each expert is applied and the
    results mixed with the per-frame gating weights.
    """

    def __init__(self, n_in, n_hidden, n_out, n_experts=N_EXPERTS):
        super().__init__()
        self.w_l1 = nn.Parameter(torch.empty(n_experts, n_in, n_hidden))
        self.b_l1 = nn.Parameter(torch.zeros(n_experts, n_hidden))
        self.w_l2 = nn.Parameter(torch.empty(n_experts, n_hidden, n_out))
        self.b_l2 = nn.Parameter(torch.zeros(n_experts, n_out))
        self.bn = nn.BatchNorm1d(n_hidden)
        for w in (self.w_l1, self.w_l2):
            bound = (6.0 / (w.shape[1] + w.shape[2])) ** 0.5
            nn.init.uniform_(w, -bound, bound)

    @staticmethod
    def _blend(x, w, b, gate):
        # x [..., i], w [e, i, o], gate [..., e] -> sum_e gate_e (x w_e + b_e)
        per_expert = torch.einsum('...i,eio->...eo', x, w) + b
        return torch.einsum('...eo,...e->...o', per_expert, gate)

    def forward(self, x, gate):
        h = self._blend(x, self.w_l1, self.b_l1, gate)
        shape = h.shape
        h = self.bn(h.reshape(-1, shape[-1])).reshape(shape)
        return self._blend(F.elu(h), self.w_l2, self.b_l2, gate)


class GatingNetwork(nn.Module):
    """Eq. 1: softmax of a 2-layer GRU(3 -> 6) over the target features."""

    def __init__(self):
        super().__init__()
        self.gru = nn.GRU(3, N_EXPERTS, num_layers=2, batch_first=True)

    def forward(self, target_features):
        out, _ = self.gru(target_features)
        return torch.softmax(out, dim=-1)


class DeixisNet(nn.Module):
    """Gating + AngleNet + recurrent module + MotionNet (section 4.2)."""

    def __init__(self, n_features=N_ANGLE):
        super().__init__()
        self.n = n_features
        self.gating_network = GatingNetwork()
        self.angle_encoder = MixtureLayerPair(n_features, LATENT, LATENT)
        self.motion_decoder = MixtureLayerPair(LATENT + 1, LATENT, N_OUT)
        self.gru = nn.GRU(LATENT, LATENT, num_layers=2, batch_first=True)

    def forward(self, user_window, avatar_window):
        """user_window, avatar_window: [B, 20, 16] rows [a0..a11, theta, phi, d, scale].

        Returns y [B, 21] for the frame after the avatar window.
        """
        n = self.n
        gate_user = self.gating_network(user_window[..., n:n + 3])
        gate_avatar = self.gating_network(avatar_window[..., n:n + 3])
        z_user = self.angle_encoder(user_window[..., :n], gate_user)
        z_avatar = self.angle_encoder(avatar_window[..., :n], gate_avatar)
        rec, _ = self.gru(z_user + z_avatar)
        c = rec[:, -1]
        motion_in = torch.cat([c, avatar_window[:, -1, n + 3:n + 4]], dim=-1)
        return self.motion_decoder(motion_in, gate_avatar[:, -1])


class PlainLayerPair(nn.Module):
    """The MLP baseline's layer pair: the same form with a single expert."""

    def __init__(self, n_in, n_hidden, n_out):
        super().__init__()
        self.l1 = nn.Linear(n_in, n_hidden)
        self.l2 = nn.Linear(n_hidden, n_out)
        self.bn = nn.BatchNorm1d(n_hidden)

    def forward(self, x):
        h = self.l1(x)
        shape = h.shape
        h = self.bn(h.reshape(-1, shape[-1])).reshape(shape)
        return self.l2(F.elu(h))


class MlpBaseline(nn.Module):
    """Section 5.1.1's MLP baseline: no gating, no experts, about the same size.

    The MoE model has 10,528 parameters; the hidden width here is chosen so
    that the MLP (taking the 15 angle+target features directly) matches it.
    """

    def __init__(self, hidden=None, n_features=N_ANGLE):
        super().__init__()
        self.n = n_features
        hidden = hidden or mlp_hidden_for(count_parameters(DeixisNet(n_features)), n_features)
        self.angle_encoder = PlainLayerPair(n_features + 3, hidden, LATENT)
        self.motion_decoder = PlainLayerPair(LATENT + 1, hidden, N_OUT)
        self.gru = nn.GRU(LATENT, LATENT, num_layers=2, batch_first=True)

    def forward(self, user_window, avatar_window):
        n = self.n
        z = self.angle_encoder(user_window[..., :n + 3]) + self.angle_encoder(avatar_window[..., :n + 3])
        rec, _ = self.gru(z)
        return self.motion_decoder(torch.cat([rec[:, -1], avatar_window[:, -1, n + 3:n + 4]], dim=-1))


def count_parameters(model):
    return sum(p.numel() for p in model.parameters())


def mlp_hidden_for(target, n_features=N_ANGLE):
    """Largest hidden width whose MLP baseline has no more parameters than target."""
    best = 1
    for h in range(1, 512):
        if count_parameters(MlpBaseline(hidden=h, n_features=n_features)) <= target:
            best = h
    return best


# Section 5.1.1's pos-rot input: head and hand positions and 6D rotations and the
# fingertip position (21 numbers) in place of the 12 angles.
N_POSROT = 21
FEATURES = {'angle': N_ANGLE, 'posrot': N_POSROT}


def make_model(kind, input_kind='angle'):
    if input_kind not in FEATURES:
        raise ValueError(f"unknown input {input_kind!r} (expected 'angle' or 'posrot')")
    n = FEATURES[input_kind]
    if kind == 'moe':
        return DeixisNet(n)
    if kind == 'mlp':
        return MlpBaseline(n_features=n)
    raise ValueError(f"unknown model kind {kind!r} (expected 'moe' or 'mlp')")
