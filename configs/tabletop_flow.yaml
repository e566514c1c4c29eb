# tabletop_flow: a flow-matching VLA (seed 000, π0-style action expert) for the tabletop arm
# (docs/tabletop.md): camera image + joint state + instruction -> 10 × 7 chunks of
# joint-position targets [q*1..q*6 (rad), s (gripper command, 1 = open)], the recorded
# `actions` of a tabletop dataset, one chunk = 1 s at the world's default 10 Hz control rate.
#
# Cameras: the policy takes several (`cameras: [front, overhead]` adds a learned per-camera
# embedding; `vla bench` measures this config with both), and the trainer feeds each listed
# camera from the episodes (`front` from obs/front, `overhead` from obs/overhead; tabletop
# recordings hold both). This recipe trains on `front` alone, the configuration measured so
# far; `--set 'policy.cameras=[front, overhead]'` trains with both (about twice the vision
# cost per example).
# Data (once):
#   vla record --task tabletop --family pick_place --episodes 200 --out data/tabletop_pick
# Train:  vla train --config configs/tabletop_flow.yaml      (docs/training.md)
policy:
  head: flow
  cameras: [front]
  image_size: 128  # the world's 128×128 cameras, no resize
  state_dim: 7     # q1..q6 (rad), gripper opening (m)
  chunk_size: 10
  action_dim: 7
  control_dt_s: 0.1  # tabletop control rate 10 Hz (TabletopConfig::control_hz)
  vit: {patch_size: 16, hidden_size: 96, num_layers: 2, num_heads: 4, intermediate_size: 192}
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
  path: data/tabletop_pick
  augment: {shift_px: 4, brightness: 0.1, contrast: 0.1, saturation: 0.1}
optim: {lr: 5.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: cosine, warmup_steps: 100, min_lr_ratio: 0.05}
steps: 3000
batch_size: 16
ema: {enabled: true, decay: 0.999}
eval_every: 250
checkpoint_every: 500
log_every: 25
seed: 0
threads: 2
out: runs/tabletop_flow
