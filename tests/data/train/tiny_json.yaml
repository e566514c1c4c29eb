# A tiny JSON-command policy in two stages (tests/train): stage 1 trains only the projector and
# the head (a plain prefix and a re: pattern), stage 2 attaches LoRA r=4 to attention + MLP and
# trains the adapters with a linear schedule (the nav_json recipe in miniature). data.path is
# set by the test.
policy:
  head: json
  image_size: 16
  chunk_size: 1
  action_dim: 2
  vit: {patch_size: 8, hidden_size: 32, num_layers: 1, num_heads: 2, intermediate_size: 64}
  backbone:
    hidden_size: 32
    intermediate_size: 64
    num_hidden_layers: 1
    num_attention_heads: 4
    num_key_value_heads: 2
tokenizer: {vocab_size: 320}
data: {kind: frames, val_batches: 1}
optim: {lr: 2.0e-3}
batch_size: 2
grad_accum: 2
eval_every: 0
checkpoint_every: 0
log_every: 2
seed: 3
threads: 1
stages:
  - name: head_only
    steps: 4
    trainable: [projector, "re:^head\\."]
  - name: lora
    steps: 4
    lr: 2.0e-4
    schedule: {kind: linear, warmup_steps: 1}
    lora:
      rank: 4
      alpha: 8
      dropout: 0
      target_modules: [attention_modules, mlp_modules]
