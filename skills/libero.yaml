# The default skill library: the 22 simulation skills of LiLo-VLA (BENCHMARK.md) over 7 skill types.
# Approach offsets are metres in the reference object's frame (origin at its bottom centre, z up,
# yaw only), with the gripper face-down; the skill policy takes over from there.
library: libero
version: 1
description: LIBERO-style tabletop skills for a Franka Panda with a parallel gripper.
retries: 3

relation_words:
  in: in
  "on": "on"
  right_of: to the right of
  left_of: to the left of

skills:
  pick:
    doc: Grasp an object and lift it off its support.
    aliases: [grab, pick_up, grasp, take, lift]
    params:
      - {name: obj, kinds: [graspable], doc: the object to pick up}
    hand: {before: empty, after: holding(obj)}
    success:
      - {predicate: lifted, args: [obj], min_rise_m: 0.03}
      - {predicate: holding, args: [obj]}
    approach:
      frame: obj
      offset_m: [0.0, 0.0, 0.20]
      categories:
        cream_cheese: [0.0, 0.0, 0.15]
        butter: [0.0, 0.0, 0.15]
        chocolate_pudding: [0.0, 0.0, 0.15]
        black_bowl: [0.0, 0.0, 0.16]
        moka_pot: [0.0, 0.0, 0.28]
        white_mug: [0.0, 0.0, 0.22]
        yellow_white_mug: [0.0, 0.0, 0.22]
        red_mug: [0.0, 0.0, 0.22]
    instruction: pick up the {obj}

  place:
    doc: Put the held object in, on, or beside a target and let go.
    aliases: [put, put_down, place_on, place_in, drop, set_down]
    params:
      - {name: obj, kinds: [graspable], doc: the held object}
      - {name: target, kinds: [container, surface], doc: where it goes}
    keywords:
      relation:
        type: choice
        choices: [in, "on", right_of, left_of]
        default_from: {param: target, by_kind: {container: in}, otherwise: "on"}
        doc: the relation that must hold afterwards (default in for a container, else on)
    hand: {before: holding(obj), after: empty}
    success:
      - {predicate: "{relation}", args: [obj, target], settled: true}
    approach:
      frame: target
      offset_m: [0.0, 0.0, 0.25]
      by_keyword:
        relation:
          right_of: [0.0, 0.15, 0.22]
          left_of: [0.0, -0.15, 0.22]
      categories:
        basket: [0.0, 0.0, 0.30]
        drawer: [0.0, 0.0, 0.26]
        stove: [0.0, 0.0, 0.30]
    instruction: put the {obj} {relation} the {target}

  stack:
    doc: Stack the held object on another object of a stackable kind (a bowl on a bowl).
    aliases: [stack_on, put_on_top]
    params:
      - {name: obj, kinds: [graspable]}
      - {name: target, kinds: [surface]}
    hand: {before: holding(obj), after: empty}
    success:
      - {predicate: "on", args: [obj, target], settled: true}
    approach:
      frame: target
      offset_m: [0.0, 0.0, 0.24]
    instruction: stack the {obj} on the {target}

  turn_on:
    doc: Turn a switch (a stove's knob) on.
    aliases: [switch_on, power_on, activate, ignite]
    params:
      - {name: obj, kinds: [switch]}
    hand: {before: empty, after: empty}
    success:
      - {predicate: turned_on, args: [obj]}
    approach:
      frame: obj
      offset_m: [0.0, 0.0, 0.20]
    instruction: turn on the {obj}

  turn_off:
    doc: Turn a switch (a stove's knob) off.
    aliases: [switch_off, power_off, deactivate]
    params:
      - {name: obj, kinds: [switch]}
    hand: {before: empty, after: empty}
    success:
      - {predicate: turned_off, args: [obj]}
    approach:
      frame: obj
      offset_m: [0.0, 0.0, 0.20]
    instruction: turn off the {obj}

  open:
    doc: Pull an articulated object (a drawer) open.
    aliases: [open_drawer, pull_open]
    params:
      - {name: obj, kinds: [articulated]}
    hand: {before: empty, after: empty}
    success:
      - {predicate: open, args: [obj]}
    approach:
      frame: obj
      offset_m: [0.22, 0.0, 0.10]
    instruction: open the {obj}

  close:
    doc: Push an articulated object (a drawer) closed.
    aliases: [close_drawer, push_closed, shut]
    params:
      - {name: obj, kinds: [articulated]}
    hand: {before: empty, after: empty}
    success:
      - {predicate: closed, args: [obj]}
    approach:
      frame: obj
      offset_m: [0.18, 0.0, 0.10]
    instruction: close the {obj}

predicates:
  in: {arity: 2, doc: "the first object is inside the second (a container)"}
  "on": {arity: 2, doc: "the first object rests on the second"}
  right_of: {arity: 2, doc: "the first object is to the right of the second, seen from the robot"}
  left_of: {arity: 2, doc: "the first object is to the left of the second, seen from the robot"}
  open: {arity: 1, doc: "the articulated object is open"}
  closed: {arity: 1, doc: "the articulated object is closed"}
  turned_on: {arity: 1, doc: "the switch is on"}
  turned_off: {arity: 1, doc: "the switch is off"}
  lifted: {arity: 1, doc: "the object is off its support"}
  holding: {arity: 1, doc: "the gripper holds the object"}
  settled: {arity: 1, doc: "the object is at rest and not held"}

catalogue:
  S1: {title: pick alphabet soup, scene: soup_cheese, call: pick(alphabet_soup)}
  S2: {title: place alphabet soup in basket, scene: soup_cheese, setup: pick(alphabet_soup), call: "place(alphabet_soup, basket)"}
  S3: {title: pick cream cheese, scene: soup_cheese, call: pick(cream_cheese)}
  S4: {title: place cream cheese in basket, scene: soup_cheese, setup: pick(cream_cheese), call: "place(cream_cheese, basket)"}
  S5: {title: pick tomato sauce, scene: soup_tomato, call: pick(tomato_sauce)}
  S6: {title: place tomato sauce in basket, scene: soup_tomato, setup: pick(tomato_sauce), call: "place(tomato_sauce, basket)"}
  S7: {title: pick black bowl, scene: kitchen_org, call: pick(black_bowl_1)}
  S8: {title: place black bowl on plate, scene: kitchen_org, setup: pick(black_bowl_1), call: "place(black_bowl_1, plate_1)"}
  S9: {title: stack black bowl on black bowl, scene: kitchen_org, setup: pick(black_bowl_3), call: "stack(black_bowl_3, black_bowl_2)"}
  S10: {title: place black bowl in bottom drawer, scene: table_org, setup: pick(black_bowl_1), call: "place(black_bowl_1, bottom_drawer)"}
  S11: {title: close bottom drawer, scene: kitchen_org, call: close(bottom_drawer)}
  S12: {title: pick moka pot, scene: stove_moka, call: pick(moka_pot)}
  S13: {title: place moka pot on stove, scene: stove_moka, setup: pick(moka_pot), call: "place(moka_pot, stove)"}
  S14: {title: turn on stove, scene: stove_moka, call: turn_on(stove)}
  S15: {title: pick butter, scene: cheese_butter, call: pick(butter)}
  S16: {title: place butter in basket, scene: cheese_butter, setup: pick(butter), call: "place(butter, basket)"}
  S17: {title: pick chocolate pudding, scene: mug_pudding, call: pick(chocolate_pudding)}
  S18: {title: place chocolate pudding right of plate, scene: mug_pudding, setup: pick(chocolate_pudding), call: "place(chocolate_pudding, plate, relation=right_of)"}
  S19: {title: pick white mug, scene: two_mugs, call: pick(white_mug)}
  S20: {title: place white mug on plate, scene: two_mugs, setup: pick(white_mug), call: "place(white_mug, plate_1)"}
  S21: {title: pick yellow and white mug, scene: two_mugs, call: pick(yellow_white_mug)}
  S22: {title: place yellow and white mug on right plate, scene: two_mugs, setup: pick(yellow_white_mug), call: "place(yellow_white_mug, plate_2)"}
