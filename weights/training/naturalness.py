"""Section 5.1.2's naturalness measure: clips, the convolutional autoencoder, FMD.

A motion is the head and right-hand joints per frame in a person's (or
avatar's) root frame: head position, head 6D, wrist position, wrist 6D and
the index fingertip, 21 numbers (metres; 6D = forward and up columns, as the
network's output). Clips are 30 frames with 15 of overlap. The autoencoder
(two 1D convolutions down, two up) is trained to reconstruct clips of the
170 cm person scaled by 0.9, 1 and 1.1; its encoder's output (per channel,
mean and spread over the clip) is the feature vector, and the Fréchet Motion Distance is the Fréchet distance
of Gaussians fitted to two sets of feature vectors.

"""
import numpy as np
import scipy.linalg
import torch
from torch import nn

from features import matrix_to_6d, normalize, quat_to_matrix, tip_from_output

CLIP_FRAMES = 30
CLIP_STEP = 15          # 15 frames of overlap
CHANNELS = 21
POSITION_SLICES = ((0, 3), (9, 12), (18, 21))   # head, wrist, fingertip
ROTATION_SLICES = ((3, 9), (12, 18))            # head, wrist 6D


def motion_from_take(take, scale=1.0):
    """[n, 21] of a take, positions scaled about the head by `scale` (section 3.3)."""
    h = take.head_pos
    hand = h + scale * (take.hand_pos - h)
    tip = h + scale * (take.tip - h)
    return np.concatenate([h, matrix_to_6d(quat_to_matrix(take.head_quat)), hand,
                           matrix_to_6d(quat_to_matrix(take.hand_quat)), tip], axis=1)


def orthonormal_from_6d(v):
    """Columns (r, u, f): forward kept, up made orthogonal to it (the engine's decoding)."""
    f = normalize(v[..., 0:3])
    u = normalize(v[..., 3:6] - np.sum(v[..., 3:6] * f, axis=-1, keepdims=True) * f)
    return np.stack([np.cross(u, f), u, f], axis=-1)


def motion_from_output(y):
    """[n, 21] from network outputs (positions as they are: pointing already times the scale)."""
    head_rot, hand_rot = orthonormal_from_6d(y[:, 0:6]), orthonormal_from_6d(y[:, 9:15])
    return np.concatenate([y[:, 6:9], matrix_to_6d(head_rot), y[:, 15:18],
                           matrix_to_6d(hand_rot), tip_from_output(y)], axis=1)


def motion_from_poses(head_pos, head_rot, hand_pos, hand_rot, tip):
    return np.concatenate([head_pos, matrix_to_6d(head_rot), hand_pos, matrix_to_6d(hand_rot), tip], axis=1)


def segment(motion, length=CLIP_FRAMES, step=CLIP_STEP):
    """Clips [k, length, C] starting every `step` frames; a motion shorter than a clip gives none."""
    starts = range(0, len(motion) - length + 1, step)
    if len(motion) < length:
        return np.zeros((0, length, motion.shape[1]))
    return np.stack([motion[s:s + length] for s in starts])


class ClipAutoencoder(nn.Module):
    """Two strided 1D convolutions down to [16, 8] per clip, two transposed ones back."""

    def __init__(self, channels=CHANNELS, hidden=64, latent=16):
        super().__init__()
        self.encoder = nn.Sequential(
            nn.Conv1d(channels, hidden, 5, stride=2, padding=2), nn.ELU(),
            nn.Conv1d(hidden, latent, 5, stride=2, padding=2))
        self.decoder = nn.Sequential(
            nn.ConvTranspose1d(latent, hidden, 5, stride=2, padding=2, output_padding=1), nn.ELU(),
            nn.ConvTranspose1d(hidden, channels, 5, stride=2, padding=2, output_padding=1))
        self.register_buffer('mean', torch.zeros(channels))
        self.register_buffer('std', torch.ones(channels))

    def encode(self, clips):
        """clips [B, 30, C] (metres, 6D) -> features [B, 2 * latent]: the encoder's 16 channels,
        their mean and standard deviation over the clip's 8 time steps (a vector short enough
        for its covariance to be estimated from a few hundred clips per person)."""
        x = ((clips - self.mean) / self.std).transpose(1, 2)
        z = self.encoder(x)
        return torch.cat([z.mean(-1), z.std(-1)], dim=1)

    def forward(self, clips):
        x = ((clips - self.mean) / self.std).transpose(1, 2)
        out = self.decoder(self.encoder(x))[:, :, :clips.shape[1]]
        return out.transpose(1, 2) * self.std + self.mean


def reconstruction_errors(clips, recon):
    """Per-frame mean position error (cm, over head, wrist, fingertip) and rotation error
    (degrees, geodesic, over head and wrist)."""
    pos = np.mean([np.linalg.norm(clips[..., a:b] - recon[..., a:b], axis=-1).mean() for a, b in POSITION_SLICES])
    rot = []
    for a, b in ROTATION_SLICES:
        r1, r2 = orthonormal_from_6d(clips[..., a:b]), orthonormal_from_6d(recon[..., a:b])
        cos = (np.einsum('...ij,...ij->...', r1, r2) - 1.0) / 2.0
        rot.append(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))).mean())
    return 100.0 * pos, float(np.mean(rot))


def train_autoencoder(train_clips, val_clips, epochs, seed=1, log=print, state=None, batch=128):
    """Adam on the MSE of standardised channels; deterministic for a seed (one thread)."""
    torch.manual_seed(seed)
    model = ClipAutoencoder()
    flat = train_clips.reshape(-1, CHANNELS)
    model.mean.copy_(torch.from_numpy(flat.mean(0)).float())
    model.std.copy_(torch.from_numpy(flat.std(0) + 1e-3).float())
    opt = torch.optim.Adam(model.parameters(), lr=2e-3)
    start = 0
    if state is not None:
        model.load_state_dict(state['model'])
        opt.load_state_dict(state['opt'])
        start = state['epoch']
    x = torch.from_numpy(train_clips).float()
    rng = np.random.default_rng([seed, 55])
    for epoch in range(start, epochs):
        model.train()
        order = rng.permutation(len(x))
        total = 0.0
        for b in range(0, len(x), batch):
            clips = x[order[b:b + batch]]
            loss = (((model(clips) - clips) / model.std) ** 2).mean()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += loss.item() * len(clips)
        if epoch % 5 == 4 or epoch == epochs - 1:
            log(f'  autoencoder epoch {epoch + 1}/{epochs}: loss {total / len(x):.4f}')
        yield epoch + 1, model, opt


@torch.no_grad()
def features(model, clips):
    model.eval()
    return model.encode(torch.from_numpy(np.asarray(clips)).float()).double().numpy()


@torch.no_grad()
def reconstruct(model, clips):
    model.eval()
    return model(torch.from_numpy(np.asarray(clips)).float()).double().numpy()


def frechet_distance(mu1, cov1, mu2, cov2):
    """|mu1 - mu2|^2 + tr(C1 + C2 - 2 (C1 C2)^1/2) (Dowson and Landau 1982)."""
    covmean, _ = scipy.linalg.sqrtm(cov1 @ cov2, disp=False)
    if not np.isfinite(covmean).all():
        eps = 1e-6 * np.eye(len(cov1))
        covmean = scipy.linalg.sqrtm((cov1 + eps) @ (cov2 + eps))
    covmean = covmean.real
    return float(np.sum((mu1 - mu2) ** 2) + np.trace(cov1) + np.trace(cov2) - 2.0 * np.trace(covmean))


def fmd(feat_a, feat_b):
    """FMD between two sets of feature vectors [n, d] (Gaussian fits, unbiased covariance)."""
    return frechet_distance(feat_a.mean(0), np.cov(feat_a, rowvar=False),
                            feat_b.mean(0), np.cov(feat_b, rowvar=False))


def jerk_mm(positions):
    """|third difference| of [n, 3] positions in mm per frame^3, one value per frame triple."""
    return 1000.0 * np.linalg.norm(np.diff(positions, n=3, axis=0), axis=1)
