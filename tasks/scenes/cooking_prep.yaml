scene: cooking_prep
description: "Dense kitchen: two stoves with knobs, two moka pots, two black bowls and two plates. Turn on each stove and put a moka pot on it; bowls onto plates."
objects:
  stove_1: {category: stove, kinds: [switch, surface]}
  stove_2: {category: stove, kinds: [switch, surface]}
  moka_pot_1: {category: moka_pot, kinds: [graspable]}
  moka_pot_2: {category: moka_pot, kinds: [graspable]}
  black_bowl_1: {category: black_bowl, kinds: [graspable, surface]}
  black_bowl_2: {category: black_bowl, kinds: [graspable, surface]}
  plate_1: {category: plate, kinds: [surface]}
  plate_2: {category: plate, kinds: [surface]}
initial: []
layout:
  regions:
    stove_1_init: {centre_m: [0.07, -0.20], half_m: [0.005, 0.005], yaw_deg: [180, 180]}
    stove_2_init: {centre_m: [0.07, 0.20], half_m: [0.005, 0.005], yaw_deg: [180, 180]}
    moka_pot_1_init: {centre_m: [-0.22, -0.30], half_m: [0.015, 0.015], yaw_deg: [-30, 30]}
    moka_pot_2_init: {centre_m: [-0.22, 0.30], half_m: [0.015, 0.015], yaw_deg: [-30, 30]}
    bowl_1_init: {centre_m: [-0.19, -0.10], half_m: [0.015, 0.015]}
    bowl_2_init: {centre_m: [-0.19, 0.10], half_m: [0.015, 0.015]}
    plate_1_init: {centre_m: [-0.05, -0.46], half_m: [0.01, 0.01]}
    plate_2_init: {centre_m: [-0.05, 0.46], half_m: [0.01, 0.01]}
  place:
    stove_1: stove_1_init
    stove_2: stove_2_init
    moka_pot_1: moka_pot_1_init
    moka_pot_2: moka_pot_2_init
    black_bowl_1: bowl_1_init
    black_bowl_2: bowl_2_init
    plate_1: plate_1_init
    plate_2: plate_2_init
