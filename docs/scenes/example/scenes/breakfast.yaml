# A scene written from scratch (docs/scenes/README.md, "Writing a scene"): a moka pot to put on the stove,
# a bowl for the plate and a cream cheese box, with up to one random distractor.
scene: breakfast
description: "Breakfast: a stove and a moka pot, a black bowl and a plate, a cream cheese box."
objects:
  stove_1: {category: stove, kinds: [switch, surface]}
  moka_pot_1: {category: moka_pot, kinds: [graspable]}
  black_bowl_1: {category: black_bowl, kinds: [graspable, surface]}
  plate_1: {category: plate, kinds: [surface]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
initial: []
layout:
  origin_m: [0.55, 0.0]
  regions:
    stove_init: {centre_m: [-0.10, 0.22], half_m: [0.01, 0.01], yaw_deg: [180, 180]}
    moka_pot_init: {centre_m: [0.05, 0.00], half_m: [0.02, 0.02], yaw_deg: [-30, 30]}
    bowl_init: {centre_m: [-0.15, -0.12], half_m: [0.02, 0.02]}
    plate_init: {centre_m: [0.12, -0.22], half_m: [0.01, 0.01]}
    cream_cheese_init: {centre_m: [-0.12, -0.32], half_m: [0.02, 0.01], yaw_deg: [-10, 10]}
    distractor_back: {centre_m: [0.17, 0.10], half_m: [0.03, 0.03]}
  place:
    stove_1: stove_init
    moka_pot_1: moka_pot_init
    black_bowl_1: bowl_init
    plate_1: plate_init
    cream_cheese_1: cream_cheese_init
  distractors:
    count: [0, 1]
    categories: [tomato_sauce, red_mug]
    regions: [distractor_back]
