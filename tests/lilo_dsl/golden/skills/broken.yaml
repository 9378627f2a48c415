library: broken
skills:
  pick:
    doc: Grasp an object.
    params:
      - {name: obj, kinds: [graspable]}
    hand: {before: empty, after: holding(thing)}
    success:
      - {predicate: lifted, args: [obj]}
    approach: {frame: obj, offset_m: [0.0, 0.0]}
    instruction: pick up the {obj}
predicates:
  lifted: {arity: -1, doc: the object is off its support}
