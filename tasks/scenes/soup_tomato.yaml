scene: soup_tomato
description: "LIBERO LIVING_ROOM_SCENE2: seven groceries and a basket; the alphabet soup and the tomato sauce go in the basket."
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
  tomato_sauce_1: {category: tomato_sauce, kinds: [graspable]}
  ketchup_1: {category: ketchup, kinds: [graspable]}
  orange_juice_1: {category: orange_juice, kinds: [graspable]}
  milk_1: {category: milk, kinds: [graspable]}
  butter_1: {category: butter, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
initial: []
layout:
  regions:
    basket_init: {centre_m: [0.00, 0.29], half_m: [0.01, 0.01]}
    milk_init: {centre_m: [0.02, -0.12], half_m: [0.015, 0.015]}
    cream_cheese_init: {centre_m: [0.14, -0.21], half_m: [0.015, 0.015], yaw_deg: [-5, 5]}
    orange_juice_init: {centre_m: [0.02, -0.27], half_m: [0.015, 0.015]}
    tomato_sauce_init: {centre_m: [-0.10, 0.05], half_m: [0.015, 0.015]}
    alphabet_soup_init: {centre_m: [-0.10, -0.15], half_m: [0.015, 0.015]}
    butter_init: {centre_m: [0.05, 0.05], half_m: [0.015, 0.015], yaw_deg: [-5, 5]}
    ketchup_init: {centre_m: [-0.25, -0.15], half_m: [0.015, 0.015], yaw_deg: [-5, 5]}
    distractor_front: {centre_m: [-0.25, 0.10], half_m: [0.02, 0.03]}
    distractor_back: {centre_m: [0.20, 0.06], half_m: [0.02, 0.03]}
  place:
    basket_1: basket_init
    milk_1: milk_init
    cream_cheese_1: cream_cheese_init
    orange_juice_1: orange_juice_init
    tomato_sauce_1: tomato_sauce_init
    alphabet_soup_1: alphabet_soup_init
    butter_1: butter_init
    ketchup_1: ketchup_init
  distractors:
    count: [1, 2]
    categories: [red_mug, white_mug, chocolate_pudding]
    regions: [distractor_front, distractor_back]
