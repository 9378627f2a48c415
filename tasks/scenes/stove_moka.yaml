scene: stove_moka
description: "LIBERO KITCHEN_SCENE3: a flat stove with a knob and a moka pot, plus random distractors."
objects:
  stove_1: {category: stove, kinds: [switch, surface]}
  moka_pot_1: {category: moka_pot, kinds: [graspable]}
initial: []
layout:
  regions:
    stove_init: {centre_m: [-0.10, 0.22], half_m: [0.01, 0.01], yaw_deg: [180, 180]}
    moka_pot_init: {centre_m: [0.05, 0.00], yaw_deg: [-30, 30]}
    distractor_left: {centre_m: [-0.05, -0.25], half_m: [0.04, 0.04]}
    distractor_back: {centre_m: [0.15, -0.10], half_m: [0.03, 0.04]}
  place:
    stove_1: stove_init
    moka_pot_1: moka_pot_init
  distractors:
    count: [1, 2]
    categories: [red_mug, ketchup, milk, tomato_sauce]
    regions: [distractor_left, distractor_back]
