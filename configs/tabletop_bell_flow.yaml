# tabletop_bell_flow: seed 003 stage 2 (§3.2.2, docs/audio_model.md): the bell task ("if the
# bell rings, pick up the tape and put it in the bin") learned by a flow-matching policy that
# hears. The audio encoder (configs/audio/encoder.yaml), the audio prefix and the aligned LM
# (configs/audio/align.yaml) are taken over from the alignment run and stay frozen; the vision
# encoder, its projector, the state token and the action expert train. Prefix:
# [front camera tokens][<audio> 4 audio tokens </audio>][state][instruction].
# Data (once):  vla record --task tabletop --family bell --episodes 200 --out data/tabletop_bell
# Before:       vla audio pretrain ... ; vla audio align ... --set 'instruction_datasets=[data/tabletop_bell]'
# Train:        vla train --config configs/tabletop_bell_flow.yaml
# Evaluate:     vla eval --task tabletop --suite bell --policy runs/tabletop_bell_flow/checkpoints/step_003000
policy:
  head: flow
  cameras: [front]
  image_size: 128
  state_dim: 7
  chunk_size: 10
  action_dim: 7
  control_dt_s: 0.1
  use_audio: true
  audio_window_s: 1.0  # the microphone's ring buffer
  audio_encoder: {widths: [32, 64, 128, 192], blocks_per_stage: 2, expansion: 4, embed_dim: 256}
  audio_prefix: {num_tokens: 4, special_tokens: true}
  vit: {patch_size: 16, hidden_size: 96, num_layers: 2, num_heads: 4, intermediate_size: 192}
  backbone:  # = configs/audio/align.yaml's lm
    hidden_size: 128
    intermediate_size: 344
    num_hidden_layers: 2
    num_attention_heads: 4
    num_key_value_heads: 2
  expert: {hidden_size: 96, intermediate_size: 256}
  flow: {steps: 10}
tokenizer: {path: runs/audio_align/tokenizer.json}
transfer: {from: runs/audio_align, modules: [audio_encoder, audio_prefix, backbone]}
data:
  kind: episodes
  path: data/tabletop_bell
  augment: {shift_px: 4, brightness: 0.1, contrast: 0.1, saturation: 0.1}
optim: {lr: 5.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: cosine, warmup_steps: 100, min_lr_ratio: 0.05}
batch_size: 16
ema: {enabled: true, decay: 0.999}
eval_every: 250
checkpoint_every: 500
log_every: 25
seed: 0
threads: 2
out: runs/tabletop_bell_flow
stages:
  - name: policy
    steps: 3000
    # Everything the alignment made stays frozen (the seed freezes the whole perception stack).
    trainable: [vision, projector, camera_embed, state_proj, head]
