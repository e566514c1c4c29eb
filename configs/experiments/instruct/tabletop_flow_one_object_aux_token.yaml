# tabletop_flow_one_object_pretrained.yaml with the readout's estimate handed to the actions:
# policy.aux_token puts the predicted object and target positions (gradient stopped) into the
# prefix as one token, as the privileged-state run had the true ones as state (11/18 reached).
# Asks whether the 2-4 cm localisation the stills teach is usable when the head cannot miss it.
base: tabletop_flow_one_object_pretrained.yaml
policy:
  aux_token: true
out: runs/tabletop_flow_one_object_aux_token
