# nav_json_dagger: one DAgger round for the JSON-command policy. The nav_json_transfer policy
# drives the nav world one command at a time; the seed-001 labelling rule (the frames' own rule)
# labels every state it visits; the policy is then fine-tuned (init) on those frames beside the
# scripted frames and the stage-1 QA set. The scripted frames are placed by geometry (stop frames
# centred, rotate frames from 0.7 m out), so they never show what a policy driving itself meets
# most: the target near and off-centre, where the nav_json_transfer policy stopped without facing
# it (16 of its 30 failures in 102 episodes).
# Data: the sets of configs/nav_json.yaml, then (the policy = the nav_json_transfer result)
#   vla record --task nav --dagger-policy runs/nav_json_transfer/checkpoints/step_011500 \
#     --episodes 300 --seed 21 --width 64 --height 64 --targets ball,medkit,ball,trash_bin \
#     --out data/nav_json_dagger1
#   (4786 frames; 11 m 20 s beside a CI run)
# Train:  vla train --config configs/experiments/nav_json_dagger/nav_json_dagger.yaml  (init = the nav_json_transfer result;
#         5 m 32 s with threads=1 beside evaluations)
# Evaluate with the camera the frames were recorded with, moves executed 0.6 m at a time:
#   vla eval --policy runs/nav_json_dagger/checkpoints/step_003000 --closed-loop 17 --held-out \
#     --width 64 --height 64 --max-move 0.6
# docs/experiments/nav.md has the figures: 96/102 closed loop (held-out 47/51), category accuracy 96.7%.
base: nav_json_transfer.yaml
policy:
  # Decoding only (init keeps the weights): a move's distance is the median of the k samples.
  json: {vote: median_distance}
out: runs/nav_json_dagger
init: runs/nav_json_transfer/checkpoints/step_011500
transfer: {from: ""}  # init brings every weight, the adapters included
stages:
  - name: dagger
    steps: 3000
    # What stage 2 trained, by name: the adapters exist already (init), so no lora block.
    trainable: [head, backbone.model.embed_tokens, projector, "*lora_A", "*lora_B"]
    lr: 3.0e-4
    # Scripted frames 3 : DAgger frames 1 : QA 1. With 2 : 1 : 1 the closed loop was the same
    # (94/102) but category accuracy on the scripted test frames fell to 94.8%.
    data:
      - {kind: frames, path: data/nav_frames_4200, weight: 3.0}
      - {kind: frames, path: data/nav_json_dagger1, weight: 1.0}
      - {kind: qa, path: data/nav_qa, weight: 1.0}
