scene: kitchen_org
description: "Dense kitchen: three black bowls, two plates, a cream cheese box, a basket and a cabinet whose bottom drawer starts open. Bowls onto plates, bowl 3 stacked on bowl 2, cheese into the basket, close the drawer."
objects:
  black_bowl_1: {category: black_bowl, kinds: [graspable, surface]}
  black_bowl_2: {category: black_bowl, kinds: [graspable, surface]}
  black_bowl_3: {category: black_bowl, kinds: [graspable, surface]}
  plate_1: {category: plate, kinds: [surface]}
  plate_2: {category: plate, kinds: [surface]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
  basket_1: {category: basket, kinds: [container]}
  bottom_drawer: {category: drawer, kinds: [container, articulated], label: bottom drawer}
initial: [open(bottom_drawer)]
layout:
  regions:
    cabinet_init: {centre_m: [0.08, 0.45], half_m: [0.005, 0.005], yaw_deg: [180, 180]}
    plate_1_init: {centre_m: [-0.15, 0.05], half_m: [0.01, 0.01]}
    plate_2_init: {centre_m: [0.11, 0.11], half_m: [0.01, 0.01]}
    bowl_1_init: {centre_m: [0.20, -0.10], half_m: [0.01, 0.01]}
    bowl_2_init: {centre_m: [0.15, -0.28], half_m: [0.01, 0.01]}
    bowl_3_init: {centre_m: [0.00, -0.15], half_m: [0.01, 0.01]}
    cream_cheese_init: {centre_m: [-0.25, -0.10], half_m: [0.01, 0.01], yaw_deg: [-5, 5]}
    basket_init: {centre_m: [-0.19, -0.36], half_m: [0.01, 0.01]}
  fixtures:
    cabinet_1: {category: cabinet, region: cabinet_init, drawer: bottom_drawer}
  place:
    plate_1: plate_1_init
    plate_2: plate_2_init
    black_bowl_1: bowl_1_init
    black_bowl_2: bowl_2_init
    black_bowl_3: bowl_3_init
    cream_cheese_1: cream_cheese_init
    basket_1: basket_init
