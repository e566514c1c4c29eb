#!/usr/bin/env python3
"""PyTorch-eager reference of libvla's flow-matching and token-head policies.

What `vla bench` and tests/bench compare libvla against: the same model (config.json +
model.safetensors of a libvla checkpoint directory) re-implemented the way most users would run
it, in PyTorch eager from Python, on the exact input tensors the C++ side dumped (images, state,
instruction ids, the flow noise) to an inputs.safetensors file.

  python3 bench/reference/vla_reference.py --model DIR --inputs FILE [--threads N]
      [--iters K] [--warmup W] [--train-batch B --train-iters K [--train-inputs FILE]]

Prints one JSON object on stdout: the actions it computed, their largest absolute difference
from the C++ actions stored in the inputs file ("expected_actions"), the same for the prefix
keys/values when the file holds them ("expected_kv.<layer>.key|value"), and its own timings
(p50/p99 in milliseconds, measured with time.perf_counter over --iters calls).

Only the Python standard library and torch are used: the safetensors reader below is the
format's JSON header plus raw little-endian buffers.
"""

import argparse
import json
import math
import struct
import sys
import time

import torch
import torch.nn.functional as F

_DTYPES = {
    "F32": torch.float32, "F64": torch.float64, "F16": torch.float16, "BF16": torch.bfloat16,
    "I64": torch.int64, "I32": torch.int32, "I16": torch.int16, "I8": torch.int8,
    "U8": torch.uint8, "BOOL": torch.bool,
}


def read_safetensors(path):
    """name -> tensor for every tensor of a safetensors file (8-byte header length, JSON, data)."""
    with open(path, "rb") as f:
        blob = f.read()
    (n,) = struct.unpack("<Q", blob[:8])
    header = json.loads(blob[8:8 + n].decode("utf-8"))
    data = memoryview(blob)[8 + n:]
    out = {}
    for name, info in header.items():
        if name == "__metadata__":
            continue
        begin, end = info["data_offsets"]
        dtype = _DTYPES[info["dtype"]]
        raw = bytearray(data[begin:end])  # writable copy: torch.frombuffer warns on read-only
        t = torch.frombuffer(raw, dtype=dtype) if end > begin else torch.empty(0, dtype=dtype)
        out[name] = t.reshape(info["shape"]).clone()
    return out


# ---------------------------------------------------------------------------------- building blocks

def rms_norm(x, w, eps):
    return x * torch.rsqrt(x.pow(2).mean(-1, keepdim=True) + eps) * w


def linear(W, prefix, x):
    return F.linear(x, W[prefix + ".weight"], W.get(prefix + ".bias"))


def rope(x, positions, theta):
    dh = x.shape[-1]
    half = dh // 2
    inv_freq = torch.pow(theta, -torch.arange(0, half, dtype=x.dtype) * (2.0 / dh))
    freqs = positions.to(x.dtype).unsqueeze(-1) * inv_freq
    cos, sin = torch.cos(freqs).unsqueeze(1), torch.sin(freqs).unsqueeze(1)
    x1, x2 = x[..., :half], x[..., half:]
    return torch.cat([x1 * cos - x2 * sin, x2 * cos + x1 * sin], -1)


def attention(q, k, v, mask):
    """q [B,H,T,Dh], k/v [B,Hkv,S,Dh], mask [B,T,S] bool or None -> [B,H,T,Dh]."""
    b, h, t, dh = q.shape
    hkv, s = k.shape[1], k.shape[2]
    g = h // hkv
    k = k.repeat_interleave(g, dim=1)
    v = v.repeat_interleave(g, dim=1)
    scores = torch.matmul(q / math.sqrt(dh), k.transpose(2, 3))
    if mask is not None:
        scores = scores.masked_fill(~mask.unsqueeze(1), -1e30)
    return torch.matmul(torch.softmax(scores, -1), v)


class Llama:
    """The backbone and the action expert's blocks (HF Llama names, GQA, RoPE, SwiGLU)."""

    def __init__(self, W, cfg):
        self.W, self.eps, self.theta = W, cfg["rms_norm_eps"], cfg["rope_theta"]
        self.heads, self.kv_heads = cfg["num_attention_heads"], cfg["num_key_value_heads"]
        self.head_dim = cfg["head_dim"] or cfg["hidden_size"] // self.heads

    def layer(self, p, x, pos, past, mask):
        W = self.W
        b, t, _ = x.shape
        h = rms_norm(x, W[p + ".input_layernorm.weight"], self.eps)
        q = linear(W, p + ".self_attn.q_proj", h).view(b, t, self.heads, self.head_dim)
        k = linear(W, p + ".self_attn.k_proj", h).view(b, t, self.kv_heads, self.head_dim)
        v = linear(W, p + ".self_attn.v_proj", h).view(b, t, self.kv_heads, self.head_dim)
        q = rope(q.transpose(1, 2), pos, self.theta)
        k = rope(k.transpose(1, 2), pos, self.theta)
        v = v.transpose(1, 2)
        if past is not None:
            k, v = torch.cat([past[0], k], 2), torch.cat([past[1], v], 2)
        a = attention(q, k, v, mask).transpose(1, 2).reshape(b, t, -1)
        x = x + linear(W, p + ".self_attn.o_proj", a)
        h = rms_norm(x, W[p + ".post_attention_layernorm.weight"], self.eps)
        m = F.silu(linear(W, p + ".mlp.gate_proj", h)) * linear(W, p + ".mlp.up_proj", h)
        return x + linear(W, p + ".mlp.down_proj", m), (k, v)


class Policy:
    def __init__(self, config, W):
        self.c, self.W = config, W
        self.backbone = Llama(W, config["backbone"])
        self.layers = config["backbone"]["num_hidden_layers"]
        if config["vision_encoder"] != "vit" and config["cameras"]:
            raise SystemExit("reference: only the ViT vision encoder is implemented")

    # --------------------------------------------------------------------------- prefix
    def vit(self, images):
        W, v = self.W, self.c["vit"]
        x = F.conv2d(images * 2.0 - 1.0, W["vision.embeddings.patch_embedding.weight"],
                     W["vision.embeddings.patch_embedding.bias"], stride=v["patch_size"])
        x = x.flatten(2).transpose(1, 2) + W["vision.embeddings.position_embedding"]
        heads, c = v["num_heads"], v["hidden_size"]
        for i in range(v["num_layers"]):
            p = "vision.encoder.layers.%d" % i
            b, t, _ = x.shape
            h = F.layer_norm(x, (c,), W[p + ".layer_norm1.weight"], W[p + ".layer_norm1.bias"])
            q, k, vv = (linear(W, p + ".self_attn.%s_proj" % n, h).view(b, t, heads, -1)
                        .transpose(1, 2) for n in "qkv")
            a = attention(q, k, vv, None).transpose(1, 2).reshape(b, t, c)
            x = x + linear(W, p + ".self_attn.o_proj", a)
            h = F.layer_norm(x, (c,), W[p + ".layer_norm2.weight"], W[p + ".layer_norm2.bias"])
            x = x + linear(W, p + ".mlp.fc2",
                           F.gelu(linear(W, p + ".mlp.fc1", h), approximate="tanh"))
        return F.layer_norm(x, (c,), W["vision.post_layernorm.weight"],
                            W["vision.post_layernorm.bias"])

    def encode_prefix(self, images, state, text_ids, text_valid):
        W, c = self.W, self.c
        parts, valid = [], []
        if c["cameras"]:
            b, n_cam = images.shape[:2]
            feats = self.vit(images.flatten(0, 1))
            tok = linear(W, "projector.linear_2", F.gelu(linear(W, "projector.linear_1", feats)))
            tok = tok.view(b, n_cam, tok.shape[1], -1) + W["camera_embed"].view(1, n_cam, 1, -1)
            parts.append(tok.flatten(1, 2))
            valid.append(torch.ones(b, parts[-1].shape[1], dtype=torch.bool))
        if c["state_dim"] > 0:
            b = state.shape[0]
            s = (state - W["state_normalizer.mean"]) / W["state_normalizer.std"].clamp_min(1e-6)
            parts.append(linear(W, "state_proj", s).unsqueeze(1))
            valid.append(torch.ones(b, 1, dtype=torch.bool))
        if c["use_instruction"]:
            parts.append(F.embedding(text_ids, W["backbone.model.embed_tokens.weight"]))
            valid.append(text_valid)
        x, key_valid = torch.cat(parts, 1), torch.cat(valid, 1)
        pos = (key_valid.long().cumsum(1) - 1).clamp_min(0)
        mask = key_valid.unsqueeze(1).expand(-1, x.shape[1], -1)
        kv = []
        for i in range(self.layers):
            x, layer_kv = self.backbone.layer("backbone.model.layers.%d" % i, x, pos, None, mask)
            kv.append(layer_kv)
        return kv, key_valid

    @staticmethod
    def suffix(key_valid, t, offset, causal):
        b, s = key_valid.shape
        pos = key_valid.long().sum(1, keepdim=True) + offset + torch.arange(t).unsqueeze(0)
        own = torch.ones(t, t, dtype=torch.bool)
        own = own.tril() if causal else own
        mask = torch.cat([key_valid.unsqueeze(1).expand(b, t, s), own.expand(b, t, t)], 2)
        return pos, mask

    # ------------------------------------------------------------------------------ flow
    def expert(self, kv, key_valid, a, tau):
        W, e = self.W, self.c["expert"]
        w = e["hidden_size"]
        b, h, _ = a.shape
        half = w // 2
        freqs = torch.exp(-math.log(10000.0) * torch.arange(half, dtype=torch.float32) / half)
        ang = (tau * 1000.0).unsqueeze(-1) * freqs
        te = torch.cat([torch.sin(ang), torch.cos(ang)], -1).unsqueeze(1).expand(b, h, -1)
        x = linear(W, "head.expert.action_in_proj", a)
        x = linear(W, "head.expert.action_time_mlp_out",
                   F.silu(linear(W, "head.expert.action_time_mlp_in", torch.cat([x, te], -1))))
        x = x + W["head.expert.step_embed"]
        pos, mask = self.suffix(key_valid, h, 0, False)
        le = e["num_layers"] or self.layers
        for i in range(le):
            x, _ = self.backbone.layer("head.expert.layers.%d" % i, x, pos,
                                       kv[i * self.layers // le], mask)
        x = rms_norm(x, W["head.expert.norm.weight"], self.c["backbone"]["rms_norm_eps"])
        return linear(W, "head.expert.action_out_proj", x)

    def flow_actions(self, kv, key_valid, noise):
        steps = self.c["flow"]["steps"]
        dt = 1.0 / steps
        a = noise
        for k in range(steps):
            tau = torch.full((a.shape[0],), k * dt)
            a = a + dt * self.expert(kv, key_valid, a, tau)
        return a

    # ----------------------------------------------------------------------------- token
    def token_actions(self, kv, key_valid):
        W, c = self.W, self.c
        h_, d_ = c["chunk_size"], c["action_dim"]
        k_bins = c["token"]["bins"]
        b = key_valid.shape[0]
        x = W["head.begin"].view(1, 1, -1).expand(b, 1, -1)
        valid, cache, out = key_valid, list(kv), []
        for j in range(h_ * d_):
            inp = x + W["head.slot_embed.weight"][j]
            _, mask = self.suffix(valid, 1, 0, True)
            pos, _ = self.suffix(key_valid, 1, j, True)  # positions count the prefix only
            for i in range(self.layers):
                inp, cache[i] = self.backbone.layer("backbone.model.layers.%d" % i, inp, pos,
                                                    cache[i], mask)
            inp = rms_norm(inp, W["backbone.model.norm.weight"],
                           c["backbone"]["rms_norm_eps"])
            valid = torch.cat([valid, torch.ones(b, 1, dtype=torch.bool)], 1)
            tok = F.linear(inp.squeeze(1), W["head.action_lm_head.weight"]).argmax(-1)
            out.append(tok)
            x = F.embedding(tok, W["head.action_embed.weight"]).unsqueeze(1)
        bins = torch.stack(out, 1).float()
        return ((bins + 0.5) * (2.0 / k_bins) - 1.0).view(b, h_, d_)

    # ------------------------------------------------------------------------------- act
    def unnormalize(self, a):
        W, mode = self.W, self.c["action_normalization"]
        if mode == "mean_std":
            return a * W["action_normalizer.std"].clamp_min(1e-6) + W["action_normalizer.mean"]
        lo, hi = ((W["action_normalizer.min"], W["action_normalizer.max"]) if mode == "min_max"
                  else (W["action_normalizer.q01"], W["action_normalizer.q99"]))
        return (a + 1.0) * 0.5 * (hi - lo).clamp_min(1e-8) + lo

    def act(self, inputs):
        kv, key_valid = self.encode_prefix(inputs.get("images"), inputs.get("state"),
                                           inputs.get("text_ids"), inputs.get("text_valid"))
        if self.c["head"] == "flow":
            a = self.flow_actions(kv, key_valid, inputs["noise"])
        elif self.c["head"] == "token":
            a = self.token_actions(kv, key_valid)
        else:
            raise SystemExit("reference: head '%s' is not implemented" % self.c["head"])
        return self.unnormalize(a[0]), kv

    # ------------------------------------------------------------------------ training
    def flow_loss(self, images, state, text_ids, text_valid, actions_norm):
        kv, key_valid = self.encode_prefix(images, state, text_ids, text_valid)
        b = actions_norm.shape[0]
        eps = torch.randn_like(actions_norm)
        ga = torch._standard_gamma(torch.full((b,), self.c["flow"]["beta_a"]))
        gb = torch._standard_gamma(torch.full((b,), self.c["flow"]["beta_b"]))
        tau = self.c["flow"]["time_scale"] * (1.0 - ga / (ga + gb))
        t3 = tau.view(b, 1, 1)
        noisy = t3 * actions_norm + (1.0 - t3) * eps
        return F.mse_loss(self.expert(kv, key_valid, noisy, tau), actions_norm - eps)

    def token_loss(self, images, state, text_ids, text_valid, actions_norm):
        """Teacher-forced cross-entropy of the action tokens (TokenHead::loss), the first step's
        tokens weighted policy.token.first_step_weight times."""
        W, c = self.W, self.c
        kv, key_valid = self.encode_prefix(images, state, text_ids, text_valid)
        k_bins = c["token"]["bins"]
        b = actions_norm.shape[0]
        bins = ((actions_norm.clamp(-1.0, 1.0) + 1.0) * (k_bins / 2.0)).floor()
        bins = bins.clamp(0, k_bins - 1).long().reshape(b, -1)
        n = bins.shape[1]
        prev = F.embedding(bins[:, :n - 1], W["head.action_embed.weight"])
        x = torch.cat([W["head.begin"].view(1, 1, -1).expand(b, 1, -1), prev], 1)
        x = x + W["head.slot_embed.weight"][:n].unsqueeze(0)
        pos, mask = self.suffix(key_valid, n, 0, True)
        for i in range(self.layers):
            x, _ = self.backbone.layer("backbone.model.layers.%d" % i, x, pos, kv[i], mask)
        x = rms_norm(x, W["backbone.model.norm.weight"], c["backbone"]["rms_norm_eps"])
        logits = F.linear(x, W["head.action_lm_head.weight"])
        w = float(c["token"].get("first_step_weight", 1.0))
        if w == 1.0:
            return F.cross_entropy(logits.reshape(-1, k_bins), bins.reshape(-1))
        # The chunk's first-step tokens (the first action_dim) count w times: a weighted mean.
        ce = F.cross_entropy(logits.reshape(-1, k_bins), bins.reshape(-1), reduction="none")
        weight = torch.ones(n)
        weight[:c["action_dim"]] = w
        return (ce.view(b, n) * weight).sum(1).mean() / weight.sum()


def percentiles(ms):
    ms = sorted(ms)
    at = lambda q: ms[int(q * (len(ms) - 1))]
    return {"p50_ms": at(0.5), "p99_ms": at(0.99), "mean_ms": sum(ms) / len(ms), "n": len(ms)}


def time_calls(fn, iters, warmup):
    for _ in range(warmup):
        fn()
    ms = []
    for _ in range(iters):
        t0 = time.perf_counter()
        fn()
        ms.append((time.perf_counter() - t0) * 1e3)
    return percentiles(ms)


def max_diff(a, b):
    return float((a.float() - b.float()).abs().max()) if a.numel() else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", required=True, help="libvla checkpoint directory")
    ap.add_argument("--inputs", required=True, help="inputs.safetensors dumped by libvla")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--iters", type=int, default=0, help="timed act() calls (0 = parity only)")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--train-batch", type=int, default=0)
    ap.add_argument("--train-iters", type=int, default=0)
    ap.add_argument("--train-inputs", default="",
                    help="actions_norm [B, H, D] (+ expected_loss, + the batch's images, "
                         "state, text_ids, text_valid) for the training batch")
    args = ap.parse_args()

    torch.set_num_threads(args.threads)
    with open(args.model + "/config.json") as f:
        config = json.load(f)
    W = read_safetensors(args.model + "/model.safetensors")
    inputs = read_safetensors(args.inputs)
    policy = Policy(config, W)
    report = {"torch_version": torch.__version__, "threads": torch.get_num_threads(),
              "head": config["head"]}
    with torch.no_grad():
        actions, kv = policy.act(inputs)
        report["actions"] = actions.flatten().tolist()
        if "expected_actions" in inputs:
            report["max_abs_diff"] = max_diff(actions, inputs["expected_actions"])
        kv_diff = 0.0
        for i, (k, v) in enumerate(kv):
            for name, t in (("key", k), ("value", v)):
                ref = inputs.get("expected_kv.%d.%s" % (i, name))
                if ref is not None:
                    kv_diff = max(kv_diff, max_diff(t, ref))
        report["kv_max_abs_diff"] = kv_diff
        if args.iters > 0:
            report["act"] = time_calls(lambda: policy.act(inputs), args.iters, args.warmup)
            report["prefix"] = time_calls(
                lambda: policy.encode_prefix(inputs.get("images"), inputs.get("state"),
                                             inputs.get("text_ids"), inputs.get("text_valid")),
                args.iters, args.warmup)
    if args.train_batch > 0 and args.train_iters > 0 and config["head"] in ("flow", "token"):
        b = args.train_batch
        params = [t.requires_grad_() for n, t in W.items()
                  if t.is_floating_point() and "normalizer" not in n and n != "answer_begin"]
        opt = torch.optim.AdamW(params, lr=1e-4, weight_decay=0.01)
        train = read_safetensors(args.train_inputs) if args.train_inputs else {}

        # The training batch's own inputs when --train-inputs holds them (distinct observations,
        # instructions padded to the batch's longest), else the act() inputs repeated b times.
        def batch_input(name):
            if name in train:
                if train[name].shape[0] != b:
                    raise SystemExit("reference: %s in %s has batch %d, --train-batch is %d"
                                     % (name, args.train_inputs, train[name].shape[0], b))
                return train[name]
            t = inputs.get(name)
            return None if t is None else t.expand(b, *t.shape[1:]).contiguous()

        batch = tuple(batch_input(n) for n in ("images", "state", "text_ids", "text_valid"))
        target = train.get("actions_norm")
        if target is None or target.shape[0] != b:
            target = torch.randn(b, config["chunk_size"], config["action_dim"])
        loss_fn = policy.flow_loss if config["head"] == "flow" else policy.token_loss
        extra = {}
        if config["head"] == "token" and "expected_loss" in train:
            # Deterministic: the same batch must give libvla's loss (parity before timing).
            with torch.no_grad():
                loss = float(loss_fn(*batch, target))
            extra = {"loss": loss, "loss_abs_diff": abs(loss - float(train["expected_loss"][0]))}

        def step():
            opt.zero_grad(set_to_none=True)
            loss = loss_fn(*batch, target)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(params, 1.0)
            opt.step()

        t = time_calls(step, args.train_iters, 2)
        report["train"] = dict(t, batch=b, samples_per_s=b * 1e3 / t["mean_ms"], **extra)
    json.dump(report, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
