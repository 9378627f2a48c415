scene: soup_cheese
description: "LIBERO LIVING_ROOM_SCENE1: alphabet soup, cream cheese, tomato sauce, ketchup and a basket on a table, plus random distractors."
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
  tomato_sauce_1: {category: tomato_sauce, kinds: [graspable]}
  ketchup_1: {category: ketchup, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
initial: []
layout:
  regions:
    basket_init: {centre_m: [0.00, 0.29], half_m: [0.01, 0.01]}
    alphabet_soup_init: {centre_m: [0.05, -0.10]}
    cream_cheese_init: {centre_m: [-0.15, 0.04], half_m: [0.02, 0.02], yaw_deg: [-5, 5]}
    tomato_sauce_init: {centre_m: [0.10, -0.20]}
    ketchup_init: {centre_m: [-0.20, -0.15], yaw_deg: [-5, 5]}
    distractor_front: {centre_m: [-0.17, -0.35], half_m: [0.03, 0.03]}
    distractor_back: {centre_m: [0.15, 0.05], half_m: [0.03, 0.05]}
  place:
    basket_1: basket_init
    alphabet_soup_1: alphabet_soup_init
    cream_cheese_1: cream_cheese_init
    tomato_sauce_1: tomato_sauce_init
    ketchup_1: ketchup_init
  distractors:
    count: [1, 2]
    categories: [red_mug, milk, orange_juice, chocolate_pudding]
    regions: [distractor_front, distractor_back]
