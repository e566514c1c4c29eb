# nav_flow: a flow-matching VLA (seed 000, π0-style action expert) learned by imitation on
# expert twist episodes of the nav world: image + instruction -> 8 × [v, ω] chunks.
# Data (once):
#   vla record --task nav --out data/nav_dart128 --episodes 600 --interface twist --perturb 0.5 --width 128 --height 128
# (128 x 128 frames are what `vla eval` and `vla serve` render; the policy resizes to 64 x 64.)
# Train:  vla train --config configs/nav_flow.yaml      (docs/training.md)
# This is the behaviour-cloning step of models/nav_demo (configs/experiments/nav_demo/): 1500
# steps on 1 thread, 35 m 31 s on the shared 2-core machine (docs/experiments/nav.md).
policy:
  head: flow
  image_size: 64
  # No proprioception: the state [x, y, yaw, v, ω] made the policy copy its previous twist
  # (v, ω) and memorise room coordinates; image + instruction decide the expert's action
  # (docs/experiments/nav.md, "Closed-loop diagnosis").
  state_dim: 0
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
  flow: {steps: 10}  # forward Euler, δ = 0.1
tokenizer: {vocab_size: 512}  # trained on the dataset's instructions
data:
  kind: episodes
  path: data/nav_dart128
  augment: {shift_px: 3, brightness: 0.1, contrast: 0.1, saturation: 0.1}
optim: {lr: 5.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: cosine, warmup_steps: 100, min_lr_ratio: 0.05}
steps: 1500
batch_size: 16
ema: {enabled: true, decay: 0.999}
eval_every: 250
checkpoint_every: 500
log_every: 25
seed: 0
threads: 1  # as models/nav_demo's behaviour cloning ran
out: runs/nav_flow
