# audio_encoder: stage 0 of the seed-003 audio pathway (docs/audio_model.md): the MobileNet-family
# audio encoder (1.4 M parameters, log-mel 64 × 101 per 1 s clip) pretrained as a multi-label
# classifier on the sound corpus (docs/audio.md), then frozen by the stages after it.
# Speech bank (once):  vla sounds --speech 200 --out data/sounds --clips 16
# Run:                 vla audio pretrain --config configs/audio/encoder.yaml --out runs/audio_encoder
encoder:
  sample_rate: 16000
  n_fft: 512      # 32 ms Hann window
  hop: 160        # 10 ms
  n_mels: 64
  widths: [32, 64, 128, 192]
  blocks_per_stage: 2
  expansion: 4
  embed_dim: 256
corpus:
  clip_s: 1.0     # the policy's microphone ring buffer
  max_sounds: 3
  min_snr_db: -5
  max_snr_db: 25
  speech_bank: data/sounds/speech_bank   # espeak-ng speech (real speech synthesis); "" = no speech class
  seed: 0
train_clips: 8000
eval_clips: 1024
steps: 2000
batch_size: 64
lr: 2.0e-3
weight_decay: 0.01
warmup_steps: 100
gain_jitter_db: 6
threads: 2
seed: 0
