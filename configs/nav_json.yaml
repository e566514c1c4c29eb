# nav_json: the seed-001 recipe with a VLM made here (no pretrained VLM can be downloaded).
#   stage 1 vlm_pretrain  vision encoder + projector + LM learn captioning / visual QA on nav
#                         scenes (answers generated from simulator state), text_loss
#   stage 2 lora          LoRA (Table 5.2: r 16, alpha 2r, dropout 0, attention + MLP) on the
#                         frame dataset, image + instruction -> JSON command, Table 5.3
#                         hyperparameters: batch 2 × accumulation 4, warmup 10, AdamW, linear,
#                         weight decay 0.01; departures (vision trainable, lr 1e-3, decision
#                         weight, QA batches mixed in) are explained at the stage
# Data (once):
#   vla record --task nav --out data/nav_qa --qa 3000 --width 64 --height 64
#   vla record --task nav --out data/nav_frames_4200 --frames 4200 --seed 1 --width 64 --height 64
#                    (stage 2: Table 4.1 proportions, 4 × its 1050 frames: 1050 overfit in 500 steps)
#   vla record --task nav --out data/nav_frames --width 64 --height 64      (Table 4.1, 1050;
#                    its test split, other scenes, is the offline evaluation set)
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
  # seed 001 §4.5: k = 10 + majority vote. decision_weight: the tokens where the command grammar
  # has a choice (move / rotate, digits, the side) weigh 5× the fixed template in the JSON loss;
  # in the plain mean they are a few percent of ~20 tokens and the model learns only the prior.
  json: {samples: 10, temperature: 0.7, decision_weight: 5.0}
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
threads: 1  # as the results row in docs/training.md was trained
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
    # Beside the adapters: the JSON head's start embedding (128 values), the (tied) token
    # embeddings — a pretrained VLM has seen JSON, this one has not, so the command tokens'
    # rows must learn (PEFT's modules_to_save) — and, departing from the seed, the vision
    # encoder + projector at lr 1e-3 (Table 5.3: 2e-4): this ViT was trained from scratch in
    # stage 1 and does not yet see where the named target is (stage-1 QA on "which side" /
    # "do you see" is at chance), and adapters at 2e-4 stayed at the label prior (16% category
    # accuracy after 1000 steps; with the vision trainable at 1e-3 the decisions start to follow
    # the image). Table 5.2/5.3 otherwise: r 16, alpha 32, dropout 0, batch 2 × 4, warmup 10,
    # linear, weight decay 0.01.
    trainable: [head, backbone.model.embed_tokens, vision, projector]
    lr: 1.0e-3
    lora:
      rank: 16
      alpha: 32
      dropout: 0.0
      bias: none
      target_modules: [attention_modules, mlp_modules]
    # A quarter of the batches are stage-1 QA (text loss): keeps the VLM skill (catastrophic
    # forgetting, seed 002): QA exact match fell 36.7 points without them, 4.4 with.
    data:
      - {kind: frames, path: data/nav_frames_4200, weight: 3.0}
      - {kind: qa, path: data/nav_qa, weight: 1.0}
