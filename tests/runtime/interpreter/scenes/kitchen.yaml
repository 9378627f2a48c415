# A small scene for the interpreter's tests: a few graspable objects, a basket, a plate, a stove
# and an open drawer.
scene: kitchen
objects:
  alphabet_soup_1: {category: alphabet_soup, kinds: [graspable]}
  cream_cheese_1:  {category: cream_cheese, kinds: [graspable]}
  tomato_sauce_1:  {category: tomato_sauce, kinds: [graspable]}
  black_bowl_1:    {category: black_bowl, kinds: [graspable, surface]}
  basket_1:        {category: basket, kinds: [container]}
  plate_1:         {category: plate, kinds: [surface]}
  stove_1:         {category: stove, kinds: [switch, surface]}
  bottom_drawer:   {category: drawer, kinds: [container, articulated]}
initial: [open(bottom_drawer)]
