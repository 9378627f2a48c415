scene: table_org
description: "Dense table: two tomato sauces, two alphabet soups, two cream cheese boxes, a basket for all six, two black bowls, a plate and a cabinet whose bottom drawer starts open."
objects:
  tomato_sauce_1: {category: tomato_sauce, kinds: [graspable]}
  tomato_sauce_2: {category: tomato_sauce, kinds: [graspable]}
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  alphabet_soup_2: {category: alphabet_soup, kinds: [graspable]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
  cream_cheese_2: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
  basket_1: {category: basket, kinds: [container]}
  black_bowl_1: {category: black_bowl, kinds: [graspable, surface]}
  black_bowl_2: {category: black_bowl, kinds: [graspable, surface]}
  plate_1: {category: plate, kinds: [surface]}
  bottom_drawer: {category: drawer, kinds: [container, articulated], label: bottom drawer}
initial: [open(bottom_drawer)]
layout:
  regions:
    cabinet_init: {centre_m: [0.08, 0.46], half_m: [0.005, 0.005], yaw_deg: [180, 180]}
    basket_init: {centre_m: [-0.13, -0.33], half_m: [0.01, 0.01]}
    plate_init: {centre_m: [0.11, 0.14], half_m: [0.01, 0.01]}
    bowl_1_init: {centre_m: [-0.18, 0.16], half_m: [0.01, 0.01]}
    bowl_2_init: {centre_m: [0.21, -0.07], half_m: [0.01, 0.01]}
    tomato_sauce_1_init: {centre_m: [0.13, -0.28], half_m: [0.01, 0.01]}
    tomato_sauce_2_init: {centre_m: [-0.02, -0.15], half_m: [0.01, 0.01]}
    alphabet_soup_1_init: {centre_m: [-0.13, -0.12], half_m: [0.01, 0.01]}
    alphabet_soup_2_init: {centre_m: [-0.25, -0.10], half_m: [0.01, 0.01]}
    cream_cheese_1_init: {centre_m: [-0.05, 0.02], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
    cream_cheese_2_init: {centre_m: [-0.25, 0.00], half_m: [0.01, 0.01], yaw_deg: [85, 95]}
  fixtures:
    cabinet_1: {category: cabinet, region: cabinet_init, drawer: bottom_drawer}
  place:
    basket_1: basket_init
    plate_1: plate_init
    black_bowl_1: bowl_1_init
    black_bowl_2: bowl_2_init
    tomato_sauce_1: tomato_sauce_1_init
    tomato_sauce_2: tomato_sauce_2_init
    alphabet_soup_1: alphabet_soup_1_init
    alphabet_soup_2: alphabet_soup_2_init
    cream_cheese_1: cream_cheese_1_init
    cream_cheese_2: cream_cheese_2_init
