scene: mug_pudding
description: "LIBERO LIVING_ROOM_SCENE6: two mugs, a plate and a chocolate pudding; the white mug goes on the plate, the pudding to the right of the plate."
objects:
  white_mug_1: {category: white_mug, kinds: [graspable]}
  red_mug_1: {category: red_mug, kinds: [graspable]}
  plate_1: {category: plate, kinds: [surface]}
  chocolate_pudding_1: {category: chocolate_pudding, kinds: [graspable]}
initial: []
layout:
  regions:
    plate_init: {centre_m: [0.15, 0.00]}
    white_mug_init: {centre_m: [-0.10, -0.15], yaw_deg: [-30, 30]}
    chocolate_pudding_init: {centre_m: [-0.05, 0.10], yaw_deg: [-5, 5]}
    red_mug_init: {centre_m: [-0.20, 0.00], yaw_deg: [-30, 30]}
    distractor_left: {centre_m: [0.00, -0.32], half_m: [0.03, 0.03]}
    distractor_right: {centre_m: [-0.14, 0.30], half_m: [0.03, 0.03]}
  place:
    plate_1: plate_init
    white_mug_1: white_mug_init
    chocolate_pudding_1: chocolate_pudding_init
    red_mug_1: red_mug_init
  distractors:
    count: [1, 2]
    categories: [ketchup, milk, alphabet_soup, orange_juice]
    regions: [distractor_left, distractor_right]
