"""Renders the README's and docs' pictures of AO with the release binary on the GPU (lavapipe
where there is no GPU), and composes the side-by-side figures. Needs Pillow.

    cargo build --release && python3 docs/images/make.py [NAME ...]

Writes docs/images/NAME.png for each figure named (all when none is). The viewer's screenshots
need a display (xvfb-run -a python3 docs/images/make.py viewer); the browser page's picture is
`node docs/images/web.mjs`.
"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

from PIL import Image, ImageDraw

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "target", "release", "sdf-vao")
OUT = os.path.join(ROOT, "docs", "images")
TMP = tempfile.mkdtemp(prefix="sdf-vao-pictures-")
# The CPU's references take minutes a picture: they are kept here, by the scene's text and the
# flags, across runs.
CACHE = os.environ.get("SDF_VAO_PICTURE_CACHE",
                       os.path.join(os.path.expanduser("~"), ".cache", "sdf-vao", "pictures"))


def cache_key(scene, flags, size):
    text = open(os.path.join(ROOT, "scenes", scene), "rb").read()
    return hashlib.sha256(text + repr((list(flags), size)).encode()).hexdigest()[:16]


def render(scene, name, *flags, size="320x240", backend="gpu"):
    """`sdf-vao render` of scenes/SCENE into a temporary PNG; its path. CPU renders are cached."""
    path = os.path.join(TMP, name + ".png")
    cached = os.path.join(CACHE, cache_key(scene, flags, size) + ".png")
    if backend == "cpu" and os.path.exists(cached):
        shutil.copy(cached, path)
        return path
    cmd = [BIN, "render", os.path.join(ROOT, "scenes", scene), "--size", size,
           "--backend", backend, "--quiet", "-o", path, *flags]
    subprocess.run(cmd, check=True)
    if backend == "cpu":
        os.makedirs(CACHE, exist_ok=True)
        shutil.copy(path, cached)
    return path


def rgb(path):
    """A render as 8-bit RGB: a 16-bit grey PNG by its top byte."""
    image = Image.open(path)
    if image.mode in ("I;16", "I;16B", "I"):
        image = image.point(lambda v: v / 257).convert("L")
    return image.convert("RGB")


def grid(rows, header=None, label_height=18):
    """Pictures in rows (lists of paths), each row the same height, with column labels."""
    images = [[rgb(p) for p in row] for row in rows]
    w = max(sum(i.width for i in row) for row in images)
    h = sum(row[0].height for row in images) + (label_height if header else 0)
    sheet = Image.new("RGB", (w, h), "white")
    draw = ImageDraw.Draw(sheet)
    y = 0
    if header:
        x = 0
        for label, image in zip(header, images[0]):
            draw.text((x + 4, 3), label, fill="black")
            x += image.width
        y = label_height
    for row in images:
        x = 0
        for image in row:
            sheet.paste(image, (x, y))
            x += image.width
        y += row[0].height
    return sheet


def save(image, name):
    path = os.path.join(OUT, name + ".png")
    image.save(path, optimize=True)
    print("wrote", os.path.relpath(path, ROOT))


def showcase_gpu():
    save(Image.open(render("showcase.toml", "showcase-gpu", size="640x480")), "showcase-gpu")


def showcase_ao():
    save(Image.open(render("showcase.toml", "showcase-ao", "--ao-only")), "showcase-ao")


def cornell_ao():
    save(Image.open(render("cornell.toml", "cornell-ao", "--ao-only")), "cornell-ao")


def stones():
    save(Image.open(render("stones.toml", "stones", size="480x360")), "stones")
    save(Image.open(render("stones.toml", "stones-ao", "--ao-only", size="480x360")), "stones-ao")


def terrain():
    save(Image.open(render("terrain.toml", "terrain", size="480x360")), "terrain")


def showcase_env():
    save(Image.open(render("showcase_env.toml", "showcase-env", size="480x360")), "showcase-env")


def thin_occluders():
    """The table, the floating balls and the shelves: the paper's step, the default, exact and
    ray-traced AO, AO only, n = 16."""
    columns = [
        ("the paper's step (taylor, volume)", ["--samples", "16", "--pipe-model", "taylor", "--pipes", "volume"]),
        ("the default", ["--samples", "16"]),
        ("exact (first hit)", ["--method", "exact", "--backend", "cpu"]),
        ("raytraced (cubic)", ["--method", "raytraced", "--backend", "cpu"]),
    ]
    rows = []
    for scene in ["table.toml", "floating.toml", "shelves.toml"]:
        row = []
        for i, (_, flags) in enumerate(columns):
            backend = "cpu" if "--backend" in flags else "gpu"
            flags = [f for f in flags if f not in ("--backend", "cpu")]
            row.append(render(scene, f"thin-{scene}-{i}", "--ao-only", *flags, backend=backend))
        rows.append(row)
    save(grid(rows, [c[0] for c in columns]), "thin-occluders")


def pictures_before_after():
    """The issue's figure: the table, the shelves, a ball near walls and the Cornell box at
    their defaults before (one sample set, no filter), decorrelated, decorrelated and denoised,
    16 frames accumulated, and exact; AO only, 320x240."""
    columns = [
        # The former default: the same bytes as a build of 43863f2 (checked on the table).
        ("one set for all (the former default)",
         ["--decorrelation", "none", "--denoise", "none", "--pipe-steps", "2"]),
        ("per-pixel pattern", ["--denoise", "none"]),
        ("per-pixel, edge-aware filter (default)", []),
        ("16 frames accumulated", ["--accumulate", "16"]),
        ("exact", ["--method", "exact"]),
    ]
    rows = []
    for scene in ["table.toml", "shelves.toml", "held_out/ball_in_corner.toml", "cornell.toml"]:
        row = []
        for i, (_, flags) in enumerate(columns):
            backend = "cpu" if "exact" in flags else "gpu"
            name = f"ba-{os.path.basename(scene)}-{i}"
            row.append(render(scene, name, "--ao-only", *flags, backend=backend))
        rows.append(row)
    save(grid(rows, [c[0] for c in columns]), "pictures-before-after")


def studio():
    """The table lit by its sky alone (as it was) and by `preset = "studio"`, shaded."""
    text = open(os.path.join(ROOT, "scenes", "table.toml")).read()
    sky_only = os.path.join(TMP, "table-sky-only.toml")
    with open(sky_only, "w") as f:
        f.write(text.replace('preset = "studio"', "sky = [0.9, 0.93, 1.0]"))
    before = render(sky_only, "studio-before")
    after = render("table.toml", "studio-after")
    save(grid([[before, after]], ["sky only (before)", 'preset = "studio"']), "studio")


def viewer(name, keys, wait=8.0):
    """A screenshot of `sdf-vao view` of the showcase at 1280x720 with its HUD, under the
    display of $DISPLAY (Xvfb), after `keys` and the reference it needs: the window accumulates
    while it waits."""
    script = os.path.join(TMP, name + ".txt")
    path = os.path.join(OUT, name + ".png")
    lines = ["0.2 key space"] + [f"{0.3 + 0.1 * i:.1f} key {k}" for i, k in enumerate(keys)]
    lines += ["1.5 settle", f"{wait:.1f} screenshot {path}", f"{wait + 0.5:.1f} quit"]
    open(script, "w").write("\n".join(lines) + "\n")
    subprocess.run([BIN, "view", os.path.join(ROOT, "scenes", "showcase.toml"), "--size",
                    "1280x720", "--hud", "--script", script], check=True)
    print("wrote", os.path.relpath(path, ROOT))


def viewers():
    viewer("viewer", ["h"])
    viewer("viewer-compare", ["o", "tab"])
    viewer("viewer-heat", ["tab", "e"])


FIGURES = {
    "showcase-gpu": showcase_gpu,
    "showcase-ao": showcase_ao,
    "cornell-ao": cornell_ao,
    "stones": stones,
    "terrain": terrain,
    "showcase-env": showcase_env,
    "thin-occluders": thin_occluders,
    "pictures-before-after": pictures_before_after,
    "studio": studio,
    "viewer": viewers,
}

if __name__ == "__main__":
    for name in sys.argv[1:] or FIGURES:
        FIGURES[name]()
