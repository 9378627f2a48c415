# The real-world skill library of LiLo-VLA (BENCHMARK.md): 8 skills over 3 skill types on a Franka Panda
# with a Robotiq 2F-85. Approach offsets are metres in the reference object's frame (origin at its
# bottom centre, z up, yaw only), the gripper face-down; the skill policy takes over from there.
library: real
version: 1
description: Real-world tabletop skills (Pi0.5 skill policy, wrist ZED Mini, FoundationPose perception).
retries: 3

relation_words:
  in: in
  "on": "on"

skills:
  pick:
    doc: Grasp an object and lift it off the table.
    aliases: [grab, pick_up, grasp, take, lift]
    params:
      - {name: obj, kinds: [graspable], doc: the object to pick up}
    hand: {before: empty, after: holding(obj)}
    success:
      - {predicate: lifted, args: [obj], min_rise_m: 0.03}
      - {predicate: holding, args: [obj]}
    approach:
      frame: obj
      offset_m: [0.0, 0.0, 0.18]
      categories:
        tape: [0.0, 0.0, 0.14]
        corn: [0.0, 0.0, 0.14]
        red_cup: [0.0, 0.0, 0.22]
        yellow_mustard: [0.0, 0.0, 0.24]
    instruction: pick up the {obj}

  place:
    doc: Put the held object in or on a target and let go.
    aliases: [put, put_down, place_on, place_in, drop, set_down]
    params:
      - {name: obj, kinds: [graspable], doc: the held object}
      - {name: target, kinds: [container, surface], doc: where it goes}
    keywords:
      relation:
        type: choice
        choices: [in, "on"]
        default_from: {param: target, by_kind: {container: in}, otherwise: "on"}
        doc: the relation that must hold afterwards (default in for a container, else on)
    hand: {before: holding(obj), after: empty}
    success:
      - {predicate: "{relation}", args: [obj, target], settled: true}
    approach:
      frame: target
      offset_m: [0.0, 0.0, 0.25]
      categories:
        basket: [0.0, 0.0, 0.32]
        plate: [0.0, 0.0, 0.22]
    instruction: put the {obj} {relation} the {target}

  hang:
    doc: >-
      Hang the held object (a roll of tape) on a hook of a rack and let go. The rack is a `surface`
      in the scene's kinds: something an object is left resting on.
    aliases: [hang_up]
    params:
      - {name: obj, kinds: [graspable], doc: the held object}
      - {name: target, kinds: [surface], doc: the rack whose hook takes the object}
    hand: {before: holding(obj), after: empty}
    success:
      - {predicate: hanging, args: [obj, target], settled: true}
    approach:
      frame: target
      # In front of the hook and above it: the policy threads the object over the hook's tip.
      offset_m: [-0.12, 0.0, 0.10]
    instruction: hang the {obj} on the {target}

predicates:
  in: {arity: 2, doc: "the first object is inside the second (a container)"}
  "on": {arity: 2, doc: "the first object rests on the second"}
  hanging: {arity: 2, doc: "the first object hangs from the second (a hook), not held"}
  lifted: {arity: 1, doc: "the object is off its support"}
  holding: {arity: 1, doc: "the gripper holds the object"}
  settled: {arity: 1, doc: "the object is at rest and not held"}

catalogue:
  S1: {title: pick the tape, scene: real_table, call: pick(tape)}
  S2: {title: hang the tape, scene: real_table, setup: pick(tape), call: "hang(tape, rack)"}
  S3: {title: pick the red cup, scene: real_table, call: pick(red_cup)}
  S4: {title: place the red cup on the plate, scene: real_table, setup: pick(red_cup), call: "place(red_cup, plate)"}
  S5: {title: pick the yellow mustard, scene: real_table, call: pick(yellow_mustard)}
  S6: {title: place the yellow mustard in the basket, scene: real_table, setup: pick(yellow_mustard), call: "place(yellow_mustard, basket)"}
  S7: {title: pick the corn, scene: real_table, call: pick(corn)}
  S8: {title: place the corn in the basket, scene: real_table, setup: pick(corn), call: "place(corn, basket)"}
