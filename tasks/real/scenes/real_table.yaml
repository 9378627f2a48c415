scene: real_table
description: >-
  The real-world table of LiLo-VLA's standard and permuted tasks: a roll of tape, a red cup, a plate,
  a yellow mustard bottle, a basket, a corn cob and a rack with a hook. Poses come from perception
  (YOLOE masks, FoundationPose), so the manifest has no layout.
objects:
  tape_1: {category: tape, kinds: [graspable]}
  red_cup_1: {category: red_cup, kinds: [graspable]}
  plate_1: {category: plate, kinds: [surface]}
  yellow_mustard_1: {category: yellow_mustard, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
  corn_1: {category: corn, kinds: [graspable]}
  rack_1: {category: rack, kinds: [surface], label: hook of the rack}
initial: []
