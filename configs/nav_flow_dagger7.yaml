# nav_flow_dagger7: the seventh DAgger round = models/nav_demo. The round-6 policy
# (configs/nav_flow_dagger6.yaml) drives alone, half of the episodes on the ball, and is
# fine-tuned (init) on the expert episodes and the three DAgger sets of rounds 5-7, a quarter each.
# Data: the three sets of configs/nav_flow_dagger6.yaml, then
#   vla record --task nav --interface twist --dagger-policy runs/nav_flow_dagger6/checkpoints/step_001500 \
#     --dagger-beta 0 --dagger-max-steps 400 --episodes 300 --seed 9 --width 128 --height 128 \
#     --targets ball,ball,medkit,trash_bin --out data/nav_dagger7
# Train:  vla train --config configs/nav_flow_dagger7.yaml  (init = the round-6 checkpoint)
policy:
  head: flow
  image_size: 64
  # No proprioception: the state [x, y, yaw, v, ω] made the policy copy its previous twist
  # (v, ω) and memorise room coordinates; image + instruction decide the expert's action
  # (docs/training.md, "Closed-loop diagnosis").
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
optim: {lr: 3.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: cosine, warmup_steps: 50, min_lr_ratio: 0.05}
steps: 1500
batch_size: 16
ema: {enabled: true, decay: 0.999}
eval_every: 250
checkpoint_every: 500
log_every: 25
seed: 0
threads: 1
out: runs/nav_flow_dagger7
init: runs/nav_flow_dagger6/checkpoints/step_001500
stages:
  - name: train
    steps: 1500
    data:
      - {kind: episodes, path: data/nav_dart128, weight: 1}
      - {kind: episodes, path: data/nav_dagger5, weight: 1}
      - {kind: episodes, path: data/nav_dagger6, weight: 1}
      - {kind: episodes, path: data/nav_dagger7, weight: 1}
