# tabletop_generalist_flow: InstructVLA's three training stages (seed 002) on the tabletop arm
# (docs/instruct.md), the Expert's policy (configs/tabletop_expert_flow.yaml) with adapters:
#
#   vlm         stage 0, which the seed takes from a pretrained VLM and which has to be trained
#               here: the whole model on scene QA and the episodes' VLA-IT annotations (text).
#   expert      stage 1, action pretraining: the VLM frozen; an action LoRA on the backbone's
#               attention, the latent action queries and the flow expert train on the episodes
#               and on motion descriptions of the same chunks (data kind `motion`).
#   generalist  stage 2, VLA-IT: everything of the Expert frozen; a language LoRA beside the
#               action LoRA on the same layers with a per-token gate between the two
#               (`language_lora`, nn/linear.h "gated"; at its start the model is exactly the
#               Expert) trains on a mix of manipulation episodes, scene QA and the four VLA-IT
#               annotation types (caption, QA, command rewriting, context instruction).
#
# Data mix of stage 2 (weights): episodes 1 and thought 1 (flow loss), annotations 1 and scene
# QA 1 (text loss).
# Data (once):
#   vla record --task tabletop --family pick_place --episodes 200 --out data/tabletop_pick
#   vla record --task tabletop --qa 2000 --seed 0 --out data/tabletop_qa
# Train:  vla train --config configs/tabletop_generalist_flow.yaml
# Eval:   vla eval --task tabletop --suite instruct [--think] --policy runs/tabletop_generalist_flow/checkpoints/final
base: tabletop_expert_flow.yaml
policy:
  cameras: [overhead]  # straight down: the objects' table positions are image positions
  expert_film: true    # the expert's camera tokens FiLM-modulated by the latent actions
threads: 1  # one thread is faster than two for this size (docs/experiments/instruct.md)
out: runs/tabletop_generalist_flow
stages:
  - name: vlm
    steps: 2000
    data:
      - {kind: qa, path: data/tabletop_qa, weight: 1}
      - {kind: annotations, path: data/tabletop_pick, weight: 1}
  - name: expert
    steps: 5000
    trainable: [latent_queries, expert_film, head]
    lora: {rank: 16, alpha: 32, target_modules: [backbone.*.q_proj, backbone.*.v_proj]}
    # Three action batches to one motion-description batch.
    data:
      - {kind: episodes, path: data/tabletop_pick, weight: 3}
      - {kind: motion, path: data/tabletop_pick, weight: 1}
  - name: generalist
    steps: 3000
    language_lora: {rank: 16, alpha: 32, target_modules: [backbone.*.q_proj, backbone.*.v_proj]}
    # Actions under the bare instruction and under instruction + response (data kind `thought`,
    # what the policy reads when it thinks before acting: vla eval --think).
    data:
      - {kind: episodes, path: data/tabletop_pick, weight: 1}
      - {kind: thought, path: data/tabletop_pick, weight: 1}
      - {kind: annotations, path: data/tabletop_pick, weight: 1}
      - {kind: qa, path: data/tabletop_qa, weight: 1}
