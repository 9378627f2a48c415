scene: overfull
description: Two distractors asked for in one region that holds one, for the distractor-warning golden test.
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
layout:
  regions:
    soup: {centre_m: [0.05, -0.10], half_m: [0.02, 0.02]}
    basket: {centre_m: [0.0, 0.26], half_m: [0.01, 0.01]}
    corner: {centre_m: [0.15, 0.0], half_m: [0.01, 0.01]}
  place:
    alphabet_soup_1: soup
    basket_1: basket
  distractors: {count: [2, 2], categories: [milk], regions: [corner]}
