#!/usr/bin/python3
"""Independent CCA reference for tests/test_cca.cpp (numpy QR + SVD, no covariance inverse).

Input file (text): line 1 "dx dy n window hop min_frames", then dx lines of X, dy lines of Y,
one line of the 0/1 mask, values separated by spaces (frames as columns).
Output: line 1 the global canonical correlations; then one line per evaluated local window
"start frames_used first_correlation"; windows with fewer than min_frames usable frames are
skipped, as headmotion::localCca does.
"""
import sys
import numpy as np


def canonical_correlations(x, y):
    # Rows are dimensions, columns frames. Canonical correlations are the singular values of
    # Qx^T Qy where Qx, Qy are orthonormal bases of the centred frame matrices' column spaces.
    xc = (x - x.mean(axis=1, keepdims=True)).T
    yc = (y - y.mean(axis=1, keepdims=True)).T
    qx, _ = np.linalg.qr(xc)
    qy, _ = np.linalg.qr(yc)
    return np.linalg.svd(qx.T @ qy, compute_uv=False)


def main():
    with open(sys.argv[1]) as f:
        dx, dy, n, window, hop, min_frames = (int(v) for v in f.readline().split())
        rows = np.array([[float(v) for v in f.readline().split()] for _ in range(dx + dy + 1)])
    x, y, mask = rows[:dx], rows[dx:dx + dy], rows[dx + dy] > 0.5
    print(" ".join(repr(float(v)) for v in canonical_correlations(x, y)))
    for start in range(0, n - window + 1, hop):
        idx = [f for f in range(start, start + window) if mask[f]]
        if len(idx) < min_frames:
            continue
        r = canonical_correlations(x[:, idx], y[:, idx])
        print(start, len(idx), repr(float(r[0])))


if __name__ == "__main__":
    main()
