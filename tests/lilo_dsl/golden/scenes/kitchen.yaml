scene: kitchen
description: The scene the golden diagnostics are checked against.
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  cream_cheese_1: {category: cream_cheese, kinds: [graspable], label: cream cheese box}
  black_bowl_1: {category: black_bowl, kinds: [graspable, surface]}
  black_bowl_2: {category: black_bowl, kinds: [graspable, surface]}
  plate_1: {category: plate, kinds: [surface]}
  basket_1: {category: basket, kinds: [container]}
  stove_1: {category: stove, kinds: [switch, surface]}
  bottom_drawer: {category: drawer, kinds: [container, articulated], label: bottom drawer}
initial: [open(bottom_drawer)]
