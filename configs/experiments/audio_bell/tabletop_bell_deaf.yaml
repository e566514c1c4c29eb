# tabletop_bell_deaf: the "audio pathway removed" ablation of seed 003 (docs/experiments/audio.md):
# configs/tabletop_bell_flow.yaml with use_audio off, everything else the same (the aligned LM as
# the frozen backbone, the same data, steps and trainable modules). It sees and reads but cannot
# hear, so when to start is something it can only guess.
# Train:  vla train --config configs/experiments/audio_bell/tabletop_bell_deaf.yaml
base: ../../tabletop_bell_flow.yaml
policy: {use_audio: false}
transfer: {from: runs/audio_align, modules: [backbone]}
out: runs/tabletop_bell_deaf
