#!/usr/bin/python3
"""The machine's float GEMM rate as OpenBLAS reaches it (numpy float32 4096×4096 matmul).
Prints "openblas_sgemm_gflops <x>"."""
import time

import numpy as np

n = 4096
a = np.random.rand(n, n).astype(np.float32)
b = np.random.rand(n, n).astype(np.float32)
a @ b
best = 0.0
for _ in range(5):
    t = time.perf_counter()
    a @ b
    best = max(best, 2 * n ** 3 / (time.perf_counter() - t) / 1e9)
print("openblas_sgemm_gflops %.1f" % best)
