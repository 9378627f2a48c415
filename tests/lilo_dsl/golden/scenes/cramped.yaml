scene: cramped
description: A basket and a plate in one region too small for both, for the layout golden test.
objects:
  basket_1: {category: basket, kinds: [container]}
  plate_1: {category: plate, kinds: [surface]}
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
layout:
  regions:
    middle: {centre_m: [0.0, 0.0], half_m: [0.01, 0.01]}
    soup: {centre_m: [-0.1, 0.2]}
  place:
    basket_1: middle
    plate_1: middle
    alphabet_soup_1: soup
