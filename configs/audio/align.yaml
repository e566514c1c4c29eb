# audio_align: stage 1 of seed 003 (§3.2.1; docs/audio_model.md): the frozen encoder of
# configs/audio/encoder.yaml aligned with a language model. A text LM (the size of the tabletop
# policies' backbone) first learns the captions; then the projector (Linear → GELU → Linear),
# the <audio> / </audio> tokens and LoRA on q/v train with symmetric InfoNCE (normalised
# embeddings, learned temperature, batch 64) + caption cross-entropy after "The sound of".
# Run:  vla audio align --config configs/audio/align.yaml --out runs/audio_align
encoder: runs/audio_encoder
corpus:
  clip_s: 1.0
  max_sounds: 3
  min_snr_db: -5
  max_snr_db: 25
  speech_bank: data/sounds/speech_bank
  seed: 0
vocab_size: 512
lm:
  hidden_size: 128
  intermediate_size: 344
  num_hidden_layers: 2
  num_attention_heads: 4
  num_key_value_heads: 2
text_captions: 20000
lm_steps: 1200
lm_lr: 2.0e-3
prefix:
  num_tokens: 4          # encoder frames pooled to 4 audio tokens
  special_tokens: true   # <audio> ... </audio>, initialised at the embedding of " audio"
lora: {rank: 8, alpha: 16, target_modules: [q_proj, v_proj]}
train_clips: 8000
eval_clips: 1024
steps: 1500
batch_size: 64          # the seed's in-batch size
lr: 1.0e-3
contrastive_weight: 1.0
generation_weight: 1.0
anchor: The sound of
threads: 2
seed: 0
