"""Short- and long-term 1D-convolutional discriminators (section 4.3, LSGAN).

Input per frame: head and hand positions and 6D rotations, and their finite
differences (linear and angular velocities); kernel 2 judges frame-to-frame
smoothness, kernel 10 continuity; the score is averaged over the sliding
window positions.
"""
import torch
from torch import nn

HEAD_HAND = [6, 7, 8, 0, 1, 2, 3, 4, 5, 15, 16, 17, 9, 10, 11, 12, 13, 14]


def motion_channels(y):
    """y [B, T, 21] -> [B, 36, T-1]: poses and their per-frame differences."""
    p = y[..., HEAD_HAND]
    v = (p[:, 1:] - p[:, :-1]) * 30.0
    return torch.cat([p[:, 1:], v], dim=-1).transpose(1, 2)


class TemporalDiscriminator(nn.Module):
    def __init__(self, kernel, width=32):
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv1d(2 * len(HEAD_HAND), width, kernel), nn.LeakyReLU(0.2),
            nn.Conv1d(width, width, 1), nn.LeakyReLU(0.2),
            nn.Conv1d(width, 1, 1))

    def forward(self, y):
        return self.net(motion_channels(y))


def lsgan_discriminator_loss(d, real, fake):
    """Eq. 6: (D(real) - 1)^2 + D(fake)^2, averaged over window positions."""
    return ((d(real) - 1) ** 2).mean() + (d(fake) ** 2).mean()


def lsgan_generator_loss(d, fake):
    """Eq. 7: (D(fake) - 1)^2."""
    return ((d(fake) - 1) ** 2).mean()
