scene: broken
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable, edible]}
  basket_1: {category: basket, kind: [container]}
initial: [open(fridge)]
