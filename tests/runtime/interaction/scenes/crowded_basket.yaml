scene: crowded_basket
description: "A basket and ten groceries (cans, boxes and cartons): more than the basket holds side by side."
objects:
  tomato_sauce_1: {category: tomato_sauce, kinds: [graspable]}
  tomato_sauce_2: {category: tomato_sauce, kinds: [graspable]}
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  alphabet_soup_2: {category: alphabet_soup, kinds: [graspable]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable]}
  cream_cheese_2: {category: cream_cheese, kinds: [graspable]}
  butter_1: {category: butter, kinds: [graspable]}
  milk_1: {category: milk, kinds: [graspable]}
  ketchup_1: {category: ketchup, kinds: [graspable]}
  orange_juice_1: {category: orange_juice, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
initial: []
layout:
  regions:
    basket_init: {centre_m: [-0.13, -0.33], half_m: [0.01, 0.01]}
    r1: {centre_m: [0.13, -0.28], half_m: [0.01, 0.01]}
    r2: {centre_m: [-0.02, -0.15], half_m: [0.01, 0.01]}
    r3: {centre_m: [-0.13, -0.12], half_m: [0.01, 0.01]}
    r4: {centre_m: [-0.25, -0.10], half_m: [0.01, 0.01]}
    r5: {centre_m: [-0.05, 0.02], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
    r6: {centre_m: [-0.25, 0.02], half_m: [0.01, 0.01], yaw_deg: [85, 95]}
    r7: {centre_m: [0.12, 0.12], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
    r8: {centre_m: [0.15, -0.08], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
    r9: {centre_m: [-0.12, 0.18], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
    r10: {centre_m: [0.05, 0.25], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
  place:
    basket_1: basket_init
    tomato_sauce_1: r1
    tomato_sauce_2: r2
    alphabet_soup_1: r3
    alphabet_soup_2: r4
    cream_cheese_1: r5
    cream_cheese_2: r6
    butter_1: r7
    milk_1: r8
    ketchup_1: r9
    orange_juice_1: r10
