#!/usr/bin/env python3
"""Writes the committed seed inputs of safetensors_fuzz into tests/fuzz/corpus/.

Run once by hand when the seeds should change; the build never runs it. Seeds are tiny so the
fuzzer's default input length stays small. `*.safetensors` seeds are whole files; `*.header`
seeds are header text, a NUL, then the data buffer (the harness adds the length prefix).
"""
import json
import pathlib
import struct

CORPUS = pathlib.Path(__file__).resolve().parent / "corpus"


def entry(dtype, shape, begin, end):
    return {"dtype": dtype, "shape": shape, "data_offsets": [begin, end]}


def whole_file(header, data=b"", pad=True):
    text = json.dumps(header, separators=(",", ":"), sort_keys=True).encode()
    if pad:
        text += b" " * ((8 - (8 + len(text)) % 8) % 8)
    return struct.pack("<Q", len(text)) + text + data


def header_seed(header, data=b""):
    return json.dumps(header, separators=(",", ":")).encode() + b"\0" + data


SEEDS = {
    "empty.safetensors": whole_file({}),
    "one_f32.safetensors": whole_file({"w": entry("F32", [2], 0, 8)}, struct.pack("<2f", 1.5, -2)),
    "metadata.safetensors": whole_file(
        {"__metadata__": {"format": "pt"}, "b": entry("BOOL", [3], 0, 3)}, b"\x01\x00\x01"),
    "every_dtype.safetensors": whole_file(
        {
            "a": entry("F64", [1], 0, 8), "b": entry("I64", [1], 8, 16),
            "c": entry("F32", [1], 16, 20), "d": entry("I32", [1], 20, 24),
            "e": entry("F16", [1], 24, 26), "f": entry("BF16", [1], 26, 28),
            "g": entry("I16", [1], 28, 30), "h": entry("I8", [1], 30, 31),
            "i": entry("U8", [1], 31, 32), "j": entry("BOOL", [0, 2], 32, 32),
        },
        bytes(range(32))),
    "scalar_unpadded.safetensors": whole_file({"s": entry("I32", [], 0, 4)}, b"\x01\x02\x03\x04",
                                              pad=False),
    "overlap.safetensors": whole_file(
        {"a": entry("U8", [4], 0, 4), "b": entry("U8", [4], 2, 6)}, b"abcdef"),
    "two_tensors.header": header_seed(
        {"x": entry("U8", [2, 2], 0, 4), "y": entry("I16", [1], 4, 6)}, b"abcdef"),
    "metadata_only.header": header_seed({"__metadata__": {"k": "v", "n": "1"}}),
}

CORPUS.mkdir(exist_ok=True)
for name, data in SEEDS.items():
    (CORPUS / name).write_bytes(data)
