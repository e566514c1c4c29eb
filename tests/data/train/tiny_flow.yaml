# A tiny flow-matching policy on a handful of twist episodes (tests/train). data.path is set by
# the test (--set data.path=...), since the episodes are recorded into a per-test temp dir.
policy:
  head: flow
  image_size: 16
  state_dim: 5
  chunk_size: 4
  action_dim: 2
  vit: {patch_size: 8, hidden_size: 32, num_layers: 1, num_heads: 2, intermediate_size: 64}
  backbone:
    hidden_size: 32
    intermediate_size: 64
    num_hidden_layers: 1
    num_attention_heads: 4
    num_key_value_heads: 2
  expert: {hidden_size: 32, intermediate_size: 64}
tokenizer: {vocab_size: 300}
data:
  kind: episodes
  workers: 2
  val_batches: 2
optim: {lr: 3.0e-3, weight_decay: 0.01, clip_grad_norm: 1.0}
schedule: {kind: cosine, warmup_steps: 5}
steps: 100
batch_size: 8
eval_every: 25
checkpoint_every: 50
log_every: 10
seed: 7
threads: 1
