#!/usr/bin/env python3
"""Writes the DOPE network test fixture: a DOPE network (docs/references.md) with every channel count
divided by 32, seeded random weights saved as a DOPE weight file is (a `module.`-prefixed
state_dict, converted to a plain dict because libtorch's pickle_load cannot read an OrderedDict),
and a reference input with the last stage's outputs as PyTorch computes them.

  python3 tools/make_dope_fixture.py src/mvf/objects/testdata

Needs python3-torch (Debian). The C++ test (objects/dope_network_test) builds the same network
from the weights by name and compares its outputs with the reference."""
import sys

import torch
from torch import nn

DIVISOR = 32


def vgg_features(d):
    # VGG19 feature layers 0-22, then DOPE's 23-26 (conv 512->256, ReLU, conv 256->128, ReLU).
    layers, c = [], 3
    for v in [64, 64, "M", 128, 128, "M", 256, 256, 256, 256, "M", 512, 512]:
        if v == "M":
            layers.append(nn.MaxPool2d(2, 2))
        else:
            layers += [nn.Conv2d(c, v // d, 3, padding=1), nn.ReLU(inplace=True)]
            c = v // d
    layers += [nn.Conv2d(c, 256 // d, 3, padding=1), nn.ReLU(inplace=True),
               nn.Conv2d(256 // d, 128 // d, 3, padding=1), nn.ReLU(inplace=True)]
    return nn.Sequential(*layers)


def stage(in_channels, out_channels, first, d):
    hidden = 128 // d
    if first:
        layers = [nn.Conv2d(in_channels, hidden, 3, padding=1), nn.ReLU(inplace=True),
                  nn.Conv2d(hidden, hidden, 3, padding=1), nn.ReLU(inplace=True),
                  nn.Conv2d(hidden, hidden, 3, padding=1), nn.ReLU(inplace=True),
                  nn.Conv2d(hidden, 512 // d, 1), nn.ReLU(inplace=True),
                  nn.Conv2d(512 // d, out_channels, 1)]
    else:
        layers = [nn.Conv2d(in_channels, hidden, 7, padding=3), nn.ReLU(inplace=True)]
        for _ in range(4):
            layers += [nn.Conv2d(hidden, hidden, 7, padding=3), nn.ReLU(inplace=True)]
        layers += [nn.Conv2d(hidden, hidden, 1), nn.ReLU(inplace=True), nn.Conv2d(hidden, out_channels, 1)]
    return nn.Sequential(*layers)


class Dope(nn.Module):
    def __init__(self, d):
        super().__init__()
        self.vgg = vgg_features(d)
        features = 128 // d
        for s in range(1, 7):
            in_channels = features if s == 1 else features + 9 + 16
            setattr(self, f"m{s}_2", stage(in_channels, 9, s == 1, d))
            setattr(self, f"m{s}_1", stage(in_channels, 16, s == 1, d))

    def forward(self, x):
        features = self.vgg(x)
        belief, affinity = self.m1_2(features), self.m1_1(features)
        for s in range(2, 7):
            joined = torch.cat([belief, affinity, features], 1)
            belief, affinity = getattr(self, f"m{s}_2")(joined), getattr(self, f"m{s}_1")(joined)
        return belief, affinity


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "."
    torch.manual_seed(7)
    net = Dope(DIVISOR).eval()
    with torch.no_grad():
        image = torch.rand(1, 3, 48, 64)
        belief, affinity = net(image)
    weights = {"module." + k: v.clone() for k, v in net.state_dict().items()}
    torch.save(weights, f"{out}/dope_tiny_weights.pth")
    torch.save({"input": image, "belief": belief, "affinity": affinity}, f"{out}/dope_tiny_reference.pth")
    print(f"{len(weights)} tensors; belief range [{belief.min():.3f}, {belief.max():.3f}]")


if __name__ == "__main__":
    main()
