# nav_json: the seed-001 recipe with a VLM made here (no pretrained VLM can be downloaded).
#   stage 1 vlm_pretrain  vision encoder + projector + LM learn captioning / visual QA on nav
#                         scenes (answers generated from simulator state), text_loss
#   stage 2 lora          LoRA (Table 5.2: r 16, alpha 2r, dropout 0, attention + MLP) on the
#                         frame dataset, image + instruction -> JSON command, Table 5.3
#                         hyperparameters: batch 2 × accumulation 4, warmup 10, AdamW, linear,
#                         weight decay 0.01, lr 2e-4; steps scaled to this machine
# Data (once):
#   vla record --task nav --out data/nav_qa --qa 3000 --width 64 --height 64
#   vla record --task nav --out data/nav_frames --width 64 --height 64      (Table 4.1, 1050)
# Train:  vla train --config configs/nav_json.yaml
# LoRA trials (Table 5.2):  --set 'stages[1].lora.rank=32' --set 'stages[1].lora.alpha=64'
policy:
  head: json
  image_size: 64
  chunk_size: 1
  action_dim: 2
  vit: {patch_size: 8, hidden_size: 96, num_layers: 2, num_heads: 4, intermediate_size: 192}
  backbone:
    hidden_size: 128
    intermediate_size: 344
    num_hidden_layers: 2
    num_attention_heads: 4
    num_key_value_heads: 2
  json: {samples: 10, temperature: 0.7}  # seed 001 §4.5: k = 10 + majority vote
tokenizer: {vocab_size: 768}  # trained on questions, answers, instructions and commands
data:
  kind: frames
  path: data/nav_frames
  augment: {shift_px: 2, brightness: 0.1, contrast: 0.1, saturation: 0.1}
optim: {lr: 2.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: linear, warmup_steps: 10}
batch_size: 2
grad_accum: 4
eval_every: 100
checkpoint_every: 500
log_every: 20
seed: 0
threads: 2
out: runs/nav_json
stages:
  - name: vlm_pretrain
    steps: 1500
    trainable: [vision, projector, camera_embed, backbone, answer_begin]
    lr: 1.0e-3
    schedule: {kind: cosine, warmup_steps: 100, min_lr_ratio: 0.05}
    batch_size: 16
    grad_accum: 1
    data:
      - {kind: qa, path: data/nav_qa, weight: 1.0}
  - name: lora
    steps: 1500
    # Beside the adapters: the JSON head's start embedding (128 values) and the (tied) token
    # embeddings. A pretrained VLM has seen JSON; this one has not, so the rows of the command
    # tokens were never trained — the usual PEFT answer for new tokens (modules_to_save).
    trainable: [head, backbone.model.embed_tokens]
    lora:
      rank: 16
      alpha: 32
      dropout: 0.0
      bias: none
      target_modules: [attention_modules, mlp_modules]
    data:
      - {kind: frames, path: data/nav_frames, weight: 1.0}
