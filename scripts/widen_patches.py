#!/usr/bin/env python3
"""Re-expresses a ViT policy checkpoint at k times its image size with k-times-larger patches.

    scripts/widen_patches.py SRC_CHECKPOINT DST_DIR [--factor 2]

The policy resizes camera frames to `image_size`; shrinking by an exact factor k averages each
k x k block (src/vla/core/image.cpp). A patch of p x p pixels at size S therefore sees the same
scene area as a patch of kp x kp pixels at size kS, and the patch embedding W [C, 3, p, p] gives
the same result at kS when every weight is spread over its k x k block and divided by k^2. The
patch count, the positions and every other tensor stay as they are, so the widened policy acts
like the source on the same frames (up to the 8-bit rounding of the resized image) and can be
fine-tuned at full resolution with `init: DST_DIR` (docs/training.md, "nav_flow recipe").

Standard library only: the safetensors layout is an 8-byte little-endian header length, a JSON
header (dtype, shape, byte offsets per tensor) and the raw little-endian data.
"""

import argparse
import array
import json
import shutil
import struct
import sys
from pathlib import Path

PATCH = "vision.embeddings.patch_embedding.weight"


def read_safetensors(path):
    raw = path.read_bytes()
    (n,) = struct.unpack("<Q", raw[:8])
    header = json.loads(raw[8 : 8 + n])
    meta = header.pop("__metadata__", None)
    base = 8 + n
    tensors = {}
    for name, info in header.items():
        begin, end = info["data_offsets"]
        tensors[name] = (info["dtype"], info["shape"], raw[base + begin : base + end])
    return meta, tensors


def write_safetensors(path, meta, tensors):
    header, blobs, offset = {}, [], 0
    if meta is not None:
        header["__metadata__"] = meta
    for name, (dtype, shape, data) in tensors.items():
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)  # data starts 8-byte aligned
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for b in blobs:
            f.write(b)
    tmp.replace(path)


def widen(weight_bytes, shape, k):
    c, ch, p, q = shape
    if p != q:
        sys.exit(f"widen_patches: {PATCH} is not square: {shape}")
    w = array.array("f")
    w.frombytes(weight_bytes)
    if sys.byteorder != "little":
        w.byteswap()
    kp = k * p
    out = array.array("f", bytes(4 * c * ch * kp * kp))
    scale = 1.0 / (k * k)
    for o in range(c * ch):
        src, dst = o * p * p, o * kp * kp
        for y in range(kp):
            for x in range(kp):
                out[dst + y * kp + x] = w[src + (y // k) * p + (x // k)] * scale
    if sys.byteorder != "little":
        out.byteswap()
    return [c, ch, kp, kp], out.tobytes()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src", type=Path, help="policy checkpoint directory (config.json, model.safetensors)")
    ap.add_argument("dst", type=Path, help="output directory (created; must not exist)")
    ap.add_argument("--factor", type=int, default=2, help="k: image size and patch size multiplier")
    a = ap.parse_args()
    if a.factor < 2:
        sys.exit("widen_patches: --factor must be at least 2")
    cfg_path, model_path = a.src / "config.json", a.src / "model.safetensors"
    for p in (cfg_path, model_path):
        if not p.is_file():
            sys.exit(f"widen_patches: {p} not found (is {a.src} a policy checkpoint?)")
    if a.dst.exists():
        sys.exit(f"widen_patches: {a.dst} already exists")
    cfg = json.loads(cfg_path.read_text())
    if cfg.get("vision_encoder", "vit") != "vit" or "vit" not in cfg:
        sys.exit("widen_patches: the checkpoint has no ViT encoder")
    meta, tensors = read_safetensors(model_path)
    if PATCH not in tensors or tensors[PATCH][0] != "F32" or len(tensors[PATCH][1]) != 4:
        sys.exit(f"widen_patches: {model_path} has no float32 [C, 3, p, p] {PATCH}")
    dtype, shape, data = tensors[PATCH]
    if shape[2] != cfg["vit"]["patch_size"]:
        sys.exit(f"widen_patches: {PATCH} is {shape}, config says patch_size {cfg['vit']['patch_size']}")
    new_shape, new_data = widen(data, shape, a.factor)
    tensors[PATCH] = (dtype, new_shape, new_data)
    cfg["image_size"] *= a.factor
    cfg["vit"]["patch_size"] *= a.factor
    # vit.image_size stays: the policy builds its ViT at the policy's image_size.

    a.dst.mkdir(parents=True)
    for f in a.src.iterdir():  # tokenizer, normalizers, plots; not the trainer's own state
        if f.is_file() and f.name not in ("config.json", "model.safetensors") and not f.name.startswith("trainer_state"):
            shutil.copy2(f, a.dst / f.name)
    (a.dst / "config.json").write_text(json.dumps(cfg, indent=2) + "\n")
    write_safetensors(a.dst / "model.safetensors", meta, tensors)
    print(f"{a.dst}: image_size {cfg['image_size']}, patch_size {cfg['vit']['patch_size']} "
          f"({PATCH} {shape} -> {new_shape})")


if __name__ == "__main__":
    main()
