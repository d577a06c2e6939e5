"""Writes sky.png: a 512x256 equirectangular sky (the convention of src/environment.rs: the
image centre looks along -z, the top row straight up), sRGB. A blue zenith fading to a warm
horizon, a bright sun low in the west-south-west, and a dim olive ground below the horizon.
Run: python3 make_sky.py (needs Pillow)."""
import math
from PIL import Image

W, H = 512, 256
SUN = (-0.75, 0.35, 0.56)  # towards the sun, unit-ish
n = math.sqrt(sum(c * c for c in SUN))
SUN = tuple(c / n for c in SUN)


def srgb(v):
    v = max(0.0, min(1.0, v))
    return round(255 * (12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055))


img = Image.new("RGB", (W, H))
for j in range(H):
    theta = math.pi * (j + 0.5) / H
    for i in range(W):
        phi = 2 * math.pi * ((i + 0.5) / W - 0.5)
        d = (math.sin(theta) * math.sin(phi), math.cos(theta), -math.sin(theta) * math.cos(phi))
        y = d[1]
        if y >= 0:
            t = y ** 0.5
            c = [0.95 * (1 - t) + 0.18 * t, 0.72 * (1 - t) + 0.32 * t, 0.5 * (1 - t) + 0.75 * t]
        else:
            t = min(1.0, -y * 4)
            c = [0.28 * (1 - t) + 0.16 * t, 0.26 * (1 - t) + 0.15 * t, 0.2 * (1 - t) + 0.1 * t]
        cos_sun = sum(a * b for a, b in zip(d, SUN))
        glow = max(0.0, cos_sun) ** 64 * 0.6 + (1.0 if cos_sun > 0.9985 else 0.0)
        c = [c[0] + glow, c[1] + 0.85 * glow, c[2] + 0.6 * glow]
        img.putpixel((i, j), tuple(srgb(v) for v in c))
img.save("sky.png")
