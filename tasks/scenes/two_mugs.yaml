scene: two_mugs
description: "LIBERO LIVING_ROOM_SCENE5: three mugs and two plates; the white mug goes on the left plate, the yellow and white mug on the right plate."
objects:
  white_mug_1: {category: white_mug, kinds: [graspable]}
  yellow_white_mug_1: {category: yellow_white_mug, kinds: [graspable], label: yellow and white mug}
  red_mug_1: {category: red_mug, kinds: [graspable]}
  plate_1: {category: plate, kinds: [surface], label: left plate}
  plate_2: {category: plate, kinds: [surface], label: right plate}
initial: []
layout:
  regions:
    plate_left: {centre_m: [0.00, -0.30]}
    plate_right: {centre_m: [0.00, 0.30]}
    white_mug_init: {centre_m: [-0.12, -0.14], half_m: [0.015, 0.015], yaw_deg: [-30, 30]}
    yellow_white_mug_init: {centre_m: [-0.05, 0.10], yaw_deg: [-30, 30]}
    red_mug_init: {centre_m: [-0.20, 0.00], yaw_deg: [-30, 30]}
    distractor_back: {centre_m: [0.16, -0.05], half_m: [0.03, 0.05]}
    distractor_right: {centre_m: [0.14, 0.14], half_m: [0.03, 0.03]}
  place:
    plate_1: plate_left
    plate_2: plate_right
    white_mug_1: white_mug_init
    yellow_white_mug_1: yellow_white_mug_init
    red_mug_1: red_mug_init
  distractors:
    count: [1, 2]
    categories: [ketchup, milk, alphabet_soup, tomato_sauce]
    regions: [distractor_back, distractor_right]
