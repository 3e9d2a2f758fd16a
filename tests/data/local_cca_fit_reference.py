#!/usr/bin/python3
"""Independent reference for the 'sequence' and 'train' local-CCA fits (tests/test_local_cca_fit.cpp).

numpy only: the canonical pair from QR + SVD of the centred frame matrices (no covariance
inverse), the signed Pearson r of the two projections per window.
Input file (text): line 1 "dx dy n window hop min_frames nt", then dx lines of X, dy lines of Y,
one line of the 0/1 mask (the scored stretch, n frames), then dx lines of Xt, dy lines of Yt,
one 0/1 mask line (the training split, nt frames).
Output: one line per evaluated window "fit start r" for fit in (sequence, train).
"""
import sys
import numpy as np


def first_pair(x, y):
    # Rows are dimensions, columns frames. x_c = Qx Rx; the SVD of Qx^T Qy gives the directions in
    # the orthonormal bases, Rx^-1 u and Ry^-1 v in the original coordinates.
    xc = (x - x.mean(axis=1, keepdims=True)).T
    yc = (y - y.mean(axis=1, keepdims=True)).T
    qx, rx = np.linalg.qr(xc)
    qy, ry = np.linalg.qr(yc)
    u, s, vt = np.linalg.svd(qx.T @ qy)
    return np.linalg.solve(rx, u[:, 0]), np.linalg.solve(ry, vt[0, :])


def windows(x, y, mask, a, b, window, hop, min_frames):
    for start in range(0, x.shape[1] - window + 1, hop):
        idx = [f for f in range(start, start + window) if mask[f]]
        if len(idx) < min_frames:
            continue
        p, q = a @ x[:, idx], b @ y[:, idx]
        yield start, float(np.corrcoef(p, q)[0, 1])


def main():
    with open(sys.argv[1]) as f:
        dx, dy, n, window, hop, min_frames, nt = (int(v) for v in f.readline().split())
        rows = [np.array([float(v) for v in f.readline().split()]) for _ in range(2 * (dx + dy + 1))]
    x, y, mask = np.array(rows[:dx]), np.array(rows[dx:dx + dy]), rows[dx + dy] > 0.5
    o = dx + dy + 1
    xt, yt, mt = np.array(rows[o:o + dx]), np.array(rows[o + dx:o + dx + dy]), rows[o + dx + dy] > 0.5
    a, b = first_pair(x[:, mask], y[:, mask])
    for start, r in windows(x, y, mask, a, b, window, hop, min_frames):
        print("sequence", start, repr(r))
    a, b = first_pair(xt[:, mt], yt[:, mt])
    for start, r in windows(x, y, mask, a, b, window, hop, min_frames):
        print("train", start, repr(r))


if __name__ == "__main__":
    main()
