#!/usr/bin/python3
"""PyTorch CPU peer of bench/train_bench.cpp: the same architectures, batch, optimiser and
thread count. Prints "<name> frames_per_s <x>" per model. Usage: torch_peer.py threads seconds"""
import sys
import time

import torch

threads = int(sys.argv[1]) if len(sys.argv) > 1 else 2
seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0
torch.set_num_threads(threads)
torch.manual_seed(0)
batch, frames = 512, 16384


def mlp(sizes, acts):
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
        if acts[i] == "tanh":
            layers.append(torch.nn.Tanh())
    return torch.nn.Sequential(*layers)


def measure(model, x, y):
    opt = torch.optim.Adam(model.parameters(), lr=2e-4)
    loss_fn = torch.nn.MSELoss()

    def step():
        idx = torch.randint(0, frames, (batch,))
        xb, yb = x[idx], y[idx]
        opt.zero_grad(set_to_none=True)
        loss = loss_fn(model(xb), yb)
        loss.backward()
        opt.step()

    for _ in range(5):
        step()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        step()
        n += 1
    return n * batch / (time.perf_counter() - start)


ae = torch.nn.Sequential(mlp([100, 512, 256, 30], ["tanh", "tanh", "linear"]),
                         mlp([30, 256, 512, 100], ["tanh", "tanh", "linear"]))
x = torch.randn(frames, 100)
print("autoencoder frames_per_s %.0f" % measure(ae, x, x), flush=True)

reg = mlp([1530, 512, 512, 512, 3], ["tanh", "tanh", "tanh", "linear"])
x = torch.randn(frames, 1530)
y = torch.randn(frames, 3)
print("regression frames_per_s %.0f" % measure(reg, x, y), flush=True)
