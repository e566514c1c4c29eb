# nav_tokens: 256-bin action tokens decoded autoregressively (seed 000, RT-2 / OpenVLA) on
# expert twist episodes of the nav world: image + instruction -> 8 × [v, ω] chunks.
# Data (once):
#   vla record --task nav --out data/nav_dart128 --episodes 600 --interface twist --perturb 0.5 --width 128 --height 128
# (the same data as configs/nav_flow.yaml; 128 x 128 frames as `vla eval` renders, resized to 64.)
# The expert set alone; first_step_weight 8: the chunk's first-step tokens count 8 times in the
# loss. Its result: docs/training.md, "Results"; why these choices: docs/experiments/nav.md.
# Train:  vla train --config configs/nav_tokens.yaml      (docs/training.md)
policy:
  head: token
  image_size: 64
  state_dim: 0  # image + instruction only, as nav_flow (docs/experiments/nav.md, "Closed-loop diagnosis")
  chunk_size: 8
  action_dim: 2
  control_dt_s: 0.1  # nav control rate 10 Hz
  vit: {patch_size: 8, hidden_size: 96, num_layers: 2, num_heads: 4, intermediate_size: 192}
  backbone:
    hidden_size: 128
    intermediate_size: 344
    num_hidden_layers: 2
    num_attention_heads: 4
    num_key_value_heads: 2
  expert: {hidden_size: 96, intermediate_size: 256}
  token: {bins: 256, temperature: 0.0, first_step_weight: 8}  # bounds: quantile normalizer
tokenizer: {vocab_size: 512}  # trained on the dataset's instructions
data:
  kind: episodes
  path: data/nav_dart128
  augment: {shift_px: 3, brightness: 0.1, contrast: 0.1, saturation: 0.1}
optim: {lr: 5.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: cosine, warmup_steps: 100, min_lr_ratio: 0.05}
steps: 2000
batch_size: 16
ema: {enabled: true, decay: 0.999}
eval_every: 250
checkpoint_every: 500
log_every: 25
seed: 0
threads: 1  # as the results row in docs/training.md was trained
out: runs/nav_tokens
stages:
  - name: train
    steps: 2000
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
