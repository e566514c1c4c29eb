# nav_json_transfer: configs/nav_json.yaml on the trunk of a trained nav_flow policy (recipe key
# `transfer`): vision encoder, projector, camera embedding and language backbone start from
# models/nav_demo instead of from scratch, with its tokenizer; the vision encoder stays frozen in
# both stages (the flow policy's encoder already finds the targets: it steers to them), the rest
# trains as in nav_json. Everything else as in nav_json, plus left-right mirrored frames
# (data.augment.hflip). docs/experiments/nav.md has the figures: with the round-7 models/nav_demo trunk
# and 10000 stage-2 steps, category accuracy 96.7% (vision only: 92.4%; from scratch 48.6%) and
# QA 38.0% -> 38.3% across stage 2.
# Data: as configs/nav_json.yaml.
# Train:  vla train --config configs/experiments/nav_json_dagger/nav_json_transfer.yaml   (transfer.from = models/nav_demo)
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
# nav_flow's tokenizer (512 tokens, trained on the instructions; byte-level BPE, so it also spells
# the answers and commands): the backbone's token embeddings are indexed by its ids.
tokenizer: {path: models/nav_demo/tokenizer.json, vocab_size: 512}
data:
  kind: frames
  path: data/nav_frames
  augment: {shift_px: 2, brightness: 0.1, contrast: 0.1, saturation: 0.1, hflip: 0.5}
optim: {lr: 2.0e-4, weight_decay: 0.01, betas: [0.9, 0.999], eps: 1.0e-8, clip_grad_norm: 1.0}
schedule: {kind: linear, warmup_steps: 10}
batch_size: 2
grad_accum: 4
eval_every: 100
checkpoint_every: 500
log_every: 20
seed: 0
threads: 1  # as the kept run was trained (docs/experiments/nav.md)
out: runs/nav_json_transfer
transfer: {from: models/nav_demo, modules: [vision, projector, camera_embed, backbone]}
stages:
  - name: vlm_pretrain
    steps: 1500
    trainable: [projector, camera_embed, backbone, answer_begin]  # vision: nav_flow's, frozen
    lr: 1.0e-3
    schedule: {kind: cosine, warmup_steps: 100, min_lr_ratio: 0.05}
    batch_size: 16
    grad_accum: 1
    data:
      - {kind: qa, path: data/nav_qa, weight: 1.0}
  - name: lora
    steps: 10000  # category accuracy 79.5% at 3500 steps, 81.9% at 4500, 96.7% at 10000 (vision only: 77.6% at 3000, 87.6% at 6000, 92.4% at 10000)
    # Beside the adapters: the JSON head's start embedding (128 values), the (tied) token
    # embeddings — a pretrained VLM has seen JSON, this one has not, so the command tokens'
    # rows must learn (PEFT's modules_to_save) — and, departing from the seed, the vision
    # encoder + projector at lr 1e-3 (Table 5.3: 2e-4): this ViT was trained from scratch in
    # stage 1 and does not yet see where the named target is (stage-1 QA on "which side" /
    # "do you see" is at chance), and adapters at 2e-4 stayed at the label prior (16% category
    # accuracy after 1000 steps; with the vision trainable at 1e-3 the decisions start to follow
    # the image). Table 5.2/5.3 otherwise: r 16, alpha 32, dropout 0, batch 2 × 4, warmup 10,
    # linear, weight decay 0.01.
    trainable: [head, backbone.model.embed_tokens, projector]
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
