"""MAE, FLIP and structure of AO-only pictures against a reference, independent of the Rust code.
Usage: score.py REF.png TEST.png [TEST.png ...]  (16- or 8-bit grey PNGs of the AO value).
FLIP: NVIDIA's flip-evaluator (LDR, 67 ppd) on the 8-bit grey picture; structure: p99 of
|AO - ref| after a separable Gaussian of sigma 2, radius 6, edges clamped; all pixels
(misses are 1 in both)."""
import sys
import numpy as np
from PIL import Image
import flip_evaluator

def load(path):
    a = np.array(Image.open(path)).astype(np.float64)
    return a / (65535.0 if a.max() > 255 else 255.0)

def blur(a, sigma=2.0):
    r = int(np.ceil(3 * sigma))
    k = np.exp(-np.arange(-r, r + 1) ** 2 / (2 * sigma * sigma))
    k /= k.sum()
    pad = np.pad(a, ((0, 0), (r, r)), mode='edge')
    a = sum(k[i] * pad[:, i:i + a.shape[1]] for i in range(2 * r + 1))
    pad = np.pad(a, ((r, r), (0, 0)), mode='edge')
    return sum(k[i] * pad[i:i + a.shape[0], :] for i in range(2 * r + 1))

def score(ref, test):
    e = test - ref
    mae = np.abs(e).mean()
    structure = np.percentile(np.abs(blur(e)), 99)
    q = lambda a: np.repeat((np.round(np.clip(a, 0, 1) * 255) / 255)[..., None], 3, axis=2).astype(np.float32)
    _, flip, _ = flip_evaluator.evaluate(q(ref), q(test), "LDR")
    return mae, flip, structure

if __name__ == '__main__':
    ref = load(sys.argv[1])
    for t in sys.argv[2:]:
        mae, flip, st = score(ref, load(t))
        print(f"{t}\tMAE {mae:.4f}\tFLIP {flip:.4f}\tstructure {st:.4f}")
