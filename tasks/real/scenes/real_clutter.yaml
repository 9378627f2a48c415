scene: real_clutter
description: >-
  The real-world table of LiLo-VLA's clutter tasks: the objects of `real_table` among distractors
  that no step touches (masked out of the skill policy's wrist view).
objects:
  tape_1: {category: tape, kinds: [graspable]}
  red_cup_1: {category: red_cup, kinds: [graspable]}
  plate_1: {category: plate, kinds: [surface]}
  yellow_mustard_1: {category: yellow_mustard, kinds: [graspable]}
  basket_1: {category: basket, kinds: [container]}
  corn_1: {category: corn, kinds: [graspable]}
  rack_1: {category: rack, kinds: [surface], label: hook of the rack}
  banana_1: {category: banana, kinds: [graspable]}
  green_cup_1: {category: green_cup, kinds: [graspable]}
  sponge_1: {category: sponge, kinds: [graspable]}
  water_bottle_1: {category: water_bottle, kinds: [graspable]}
  bowl_1: {category: bowl, kinds: [graspable, surface]}
initial: []
