# Replies of LLM planners, as they write them, with the program each one means (bench_repair --replies).
# Written for lilo's own bench (benchmarks/bench_repair.py); `intended: null` means the reply is ambiguous
# and must stay broken (repair may not guess). Scenes are tasks/scenes/<scene>.yaml; the library is libero.
replies:
- id: sep-arrow-fat
  kind: separator
  scene: stove_moka
  reply: turn_on(stove_1) => pick(moka_pot_1) => place(moka_pot_1, stove_1)
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: sep-semicolon
  kind: separator
  scene: kitchen_org
  reply: pick(black_bowl_1); place(black_bowl_1, plate_1); pick(black_bowl_2); place(black_bowl_2, plate_2)
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> pick(black_bowl_2) -> place(black_bowl_2, plate_2)
- id: sep-lines
  kind: separator
  scene: soup_cheese
  reply: 'Here is the plan:


    pick(alphabet_soup_1)

    place(alphabet_soup_1, basket_1)

    pick(cream_cheese_1)

    place(cream_cheese_1, basket_1)

    '
  intended: pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)
- id: sep-numbered
  kind: separator
  scene: kitchen_org
  reply: '1. pick(black_bowl_3)

    2. stack(black_bowl_3, black_bowl_2)

    3. close(bottom_drawer)'
  intended: pick(black_bowl_3) -> stack(black_bowl_3, black_bowl_2) -> close(bottom_drawer)
- id: sep-step-labels
  kind: separator
  scene: kitchen_org
  reply: 'Step 1: pick(cream_cheese_1)

    Step 2: place(cream_cheese_1, basket_1)

    Step 3: close(bottom_drawer)'
  intended: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1) -> close(bottom_drawer)
- id: sep-unicode-arrow
  kind: separator
  scene: mug_pudding
  reply: pick(chocolate_pudding_1) → place(chocolate_pudding_1, plate_1, relation=right_of)
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: sep-bullets
  kind: separator
  scene: two_mugs
  reply: 'The steps:

    - pick(white_mug_1)

    - place(white_mug_1, plate_1)

    - pick(yellow_white_mug_1)

    - place(yellow_white_mug_1, plate_2)

    '
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1) -> pick(yellow_white_mug_1) -> place(yellow_white_mug_1, plate_2)
- id: sep-then-words
  kind: separator
  scene: stove_moka
  reply: First turn_on(stove_1), then pick(moka_pot_1), and finally place(moka_pot_1, stove_1).
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: sep-numbered-explained
  kind: separator
  scene: cheese_butter
  reply: 'To solve this:

    1. pick(butter_1) - grab the butter

    2. place(butter_1, basket_1) - drop it in the basket

    3. pick(cream_cheese_1)

    4. place(cream_cheese_1, basket_1)

    This leaves the hand empty.'
  intended: pick(butter_1) -> place(butter_1, basket_1) -> pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)
- id: sep-prose-inline
  kind: separator
  scene: soup_tomato
  reply: I will do pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1) which completes the task.
  intended: pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1)
- id: sep-step-option
  kind: separator
  scene: kitchen_org
  reply: 'Step 1: pick(black_bowl_1)

    Step 2: place(black_bowl_1, plate_1)

    Step 3: close(bottom_drawer) [retries=5,]'
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> close(bottom_drawer) [retries=5]
- id: sep-numbered-paren
  kind: separator
  scene: table_org
  reply: '1) pick(black_bowl_1)

    2) place(black_bowl_1, bottom_drawer)

    3) close(bottom_drawer)'
  intended: pick(black_bowl_1) -> place(black_bowl_1, bottom_drawer) -> close(bottom_drawer)
- id: sep-mixed
  kind: separator
  scene: kitchen_org
  reply: 'pick(black_bowl_1) -> place(black_bowl_1, plate_1); pick(black_bowl_2) => place(black_bowl_2, plate_2)

    close(bottom_drawer)'
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> pick(black_bowl_2) -> place(black_bowl_2, plate_2) -> close(bottom_drawer)
- id: sep-step-prose
  kind: separator
  scene: stove_moka
  reply: 'Step 1: Turn on the stove: turn_on(stove_1)

    Step 2: Pick up the moka pot: pick(moka_pot_1)

    Step 3: Put it on the stove: place(moka_pot_1, stove_1)'
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: fence-python-quoted
  kind: fence
  scene: kitchen_org
  reply: 'Sure:

    ```python

    pick("black_bowl_1")

    place("black_bowl_1", "plate_1")

    close("bottom_drawer")

    ```'
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> close(bottom_drawer)
- id: fence-python-single
  kind: fence
  scene: mug_pudding
  reply: '```python

    pick(''chocolate_pudding_1'')

    place(''chocolate_pudding_1'', ''plate_1'', relation=''right_of'')

    ```'
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: fence-lilo-semicolons
  kind: fence
  scene: soup_cheese
  reply: '```lilo

    scene soup_cheese

    pick(alphabet_soup_1); place(alphabet_soup_1, basket_1)

    ```'
  intended: 'scene soup_cheese

    pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)'
- id: fence-untagged-numbered
  kind: fence
  scene: two_mugs
  reply: '```

    1. pick(white_mug_1)

    2. place(white_mug_1, plate_1)

    ```'
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1)
- id: fence-reasoning-then-lilo
  kind: fence
  scene: stove_moka
  reply: 'The pot must be on the stove and the stove on. I could pick(moka_pot_1) first, but turning on first is fine.


    ```lilo

    scene stove_moka

    goal on(moka_pot_1, stove_1) and turned_on(stove_1)

    turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)

    ```'
  intended: 'scene stove_moka

    goal on(moka_pot_1, stove_1) and turned_on(stove_1)

    turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)'
- id: fence-two-lilo
  kind: fence
  scene: soup_tomato
  reply: 'Draft:

    ```lilo

    pick(tomato_sauce_1)

    ```

    Final:

    ```lilo

    pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1)

    ```'
  intended: pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1)
- id: fence-lilo-missing-comma
  kind: fence
  scene: kitchen_org
  reply: '```lilo

    pick(black_bowl_1) -> place(black_bowl_1 plate_1)

    ```'
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1)
- id: fence-python-robot
  kind: fence
  scene: stove_moka
  reply: '```python

    robot.turn_on(''stove_1'')

    robot.pick(''moka_pot_1'')

    robot.place(''moka_pot_1'', ''stove_1'')

    ```'
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: fence-lilo-lines
  kind: fence
  scene: cheese_butter
  reply: '```lilo

    scene cheese_butter

    goal in(butter_1, basket_1)

    pick(butter_1)

    place(butter_1, basket_1)

    ```'
  intended: 'scene cheese_butter

    goal in(butter_1, basket_1)

    pick(butter_1) -> place(butter_1, basket_1)'
- id: json-strings
  kind: json
  scene: soup_cheese
  reply: '["pick(cream_cheese_1)", "place(cream_cheese_1, basket_1)"]'
  intended: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)
- id: json-objects-args
  kind: json
  scene: kitchen_org
  reply: '[{"skill": "pick", "args": ["black_bowl_1"]}, {"skill": "place", "args": ["black_bowl_1", "plate_1"]}, {"skill": "close", "args": ["bottom_drawer"]}]'
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> close(bottom_drawer)
- id: json-objects-by-name
  kind: json
  scene: mug_pudding
  reply: '[{"action": "pick", "arguments": {"obj": "chocolate_pudding_1"}}, {"action": "place", "arguments": {"obj": "chocolate_pudding_1", "target": "plate_1", "relation": "right_of"}}]'
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: json-plan-key
  kind: json
  scene: stove_moka
  reply: 'Here is the plan as JSON:

    {"plan": ["turn_on(stove_1)", "pick(moka_pot_1)", "place(moka_pot_1, stove_1)"]}'
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: json-fenced-steps
  kind: json
  scene: two_mugs
  reply: '```json

    {"steps": [{"skill": "pick", "objects": ["white_mug_1"]}, {"skill": "place", "objects": ["white_mug_1", "plate_1"]}]}

    ```'
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1)
- id: json-retries-key
  kind: json
  scene: kitchen_org
  reply: '[{"skill": "close", "args": ["bottom_drawer"], "retries": 5}]'
  intended: close(bottom_drawer) [retries=5]
- id: json-scene-goal
  kind: json
  scene: cheese_butter
  reply: '{"scene": "cheese_butter", "goal": "in(butter_1, basket_1)", "steps": ["pick(butter_1)", "place(butter_1, basket_1)"]}'
  intended: 'scene cheese_butter

    goal in(butter_1, basket_1)

    pick(butter_1) -> place(butter_1, basket_1)'
- id: json-options-dict
  kind: json
  scene: soup_tomato
  reply: '[{"skill": "pick", "args": ["ketchup_1"], "options": {"retries": 2, "on_fail": "skip"}}, {"skill": "place", "args": ["ketchup_1", "basket_1"]}]'
  intended: pick(ketchup_1) [retries=2, on_fail=skip] -> place(ketchup_1, basket_1)
- id: json-name-key
  kind: json
  scene: soup_cheese
  reply: '{"actions": [{"name": "pick", "params": ["alphabet_soup_1"]}, {"name": "place", "params": ["alphabet_soup_1", "basket_1"]}]}'
  intended: pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)
- id: py-kw-by-name
  kind: python
  scene: kitchen_org
  reply: pick(obj=black_bowl_1) -> place(obj=black_bowl_1, target=plate_1)
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1)
- id: py-kw-reordered
  kind: python
  scene: two_mugs
  reply: pick(obj=white_mug_1) -> place(target=plate_1, obj=white_mug_1)
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1)
- id: py-trailing-commas
  kind: python
  scene: soup_cheese
  reply: pick(ketchup_1,) -> place(ketchup_1, basket_1,)
  intended: pick(ketchup_1) -> place(ketchup_1, basket_1)
- id: py-quoted-args
  kind: python
  scene: cheese_butter
  reply: pick("butter_1") -> place("butter_1", "basket_1")
  intended: pick(butter_1) -> place(butter_1, basket_1)
- id: py-quoted-kw
  kind: python
  scene: mug_pudding
  reply: pick(obj="chocolate_pudding_1") -> place(obj="chocolate_pudding_1", target="plate_1", relation="right_of")
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: py-option-as-kw
  kind: python
  scene: kitchen_org
  reply: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1) -> close(bottom_drawer, retries=5)
  intended: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1) -> close(bottom_drawer) [retries=5]
- id: py-mixed-positional-kw
  kind: python
  scene: two_mugs
  reply: pick(yellow_white_mug_1) -> place(yellow_white_mug_1, target=plate_2)
  intended: pick(yellow_white_mug_1) -> place(yellow_white_mug_1, plate_2)
- id: py-lines-quoted-trailing
  kind: python
  scene: stove_moka
  reply: '```python

    turn_on(''stove_1'',)

    pick(''moka_pot_1'',)

    place(''moka_pot_1'', ''stove_1'',)

    ```'
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: name-upper
  kind: skill
  scene: soup_tomato
  reply: PICK(tomato_sauce_1) -> PLACE(tomato_sauce_1, basket_1)
  intended: pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1)
- id: name-title
  kind: skill
  scene: kitchen_org
  reply: Pick(black_bowl_3) -> Stack(black_bowl_3, black_bowl_2)
  intended: pick(black_bowl_3) -> stack(black_bowl_3, black_bowl_2)
- id: alias-grab-put
  kind: skill
  scene: cheese_butter
  reply: grab(butter_1) -> put(butter_1, basket_1)
  intended: pick(butter_1) -> place(butter_1, basket_1)
- id: alias-switch-on
  kind: skill
  scene: stove_moka
  reply: switch_on(stove_1) -> pick_up(moka_pot_1) -> put_down(moka_pot_1, stove_1)
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: alias-shut
  kind: skill
  scene: kitchen_org
  reply: grasp(cream_cheese_1) -> place(cream_cheese_1, basket_1) -> shut(bottom_drawer)
  intended: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1) -> close(bottom_drawer)
- id: alias-upper
  kind: skill
  scene: two_mugs
  reply: GRAB(white_mug_1) -> PUT(white_mug_1, plate_1)
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1)
- id: obj-category-word
  kind: object
  scene: soup_cheese
  reply: pick(soup) -> place(soup, basket)
  intended: pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)
- id: obj-pudding
  kind: object
  scene: mug_pudding
  reply: pick(pudding) -> place(pudding, plate, relation=right_of)
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: obj-label
  kind: object
  scene: two_mugs
  reply: pick(white_mug) -> place(white_mug, left_plate) -> pick(yellow_white_mug) -> place(yellow_white_mug, right_plate)
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1) -> pick(yellow_white_mug_1) -> place(yellow_white_mug_1, plate_2)
- id: obj-label-quoted
  kind: object
  scene: two_mugs
  reply: pick("white mug") -> place("white mug", "left plate")
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1)
- id: obj-case
  kind: object
  scene: kitchen_org
  reply: pick(Black_Bowl_1) -> place(Black_Bowl_1, Plate_1)
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1)
- id: obj-moka
  kind: object
  scene: stove_moka
  reply: turn_on(stove) -> pick(pot) -> place(pot, stove)
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: obj-cheese-box
  kind: object
  scene: soup_cheese
  reply: pick(cream_cheese_box) -> place(cream_cheese_box, basket)
  intended: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)
- id: obj-juice
  kind: object
  scene: soup_tomato
  reply: pick(juice) -> place(juice, basket)
  intended: pick(orange_juice_1) -> place(orange_juice_1, basket_1)
- id: val-word-number
  kind: value
  scene: kitchen_org
  reply: close(bottom_drawer) [retries=three]
  intended: close(bottom_drawer) [retries=3]
- id: val-string-number
  kind: value
  scene: soup_cheese
  reply: pick(ketchup_1) [retries="3"] -> place(ketchup_1, basket_1)
  intended: pick(ketchup_1) [retries=3] -> place(ketchup_1, basket_1)
- id: val-string-choice
  kind: value
  scene: mug_pudding
  reply: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation="right_of")
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: val-time-no-unit
  kind: value
  scene: stove_moka
  reply: turn_on(stove_1) [timeout=10] -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
  intended: turn_on(stove_1) [timeout=10s] -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: val-time-string
  kind: value
  scene: cheese_butter
  reply: pick(butter_1) [timeout="20s"] -> place(butter_1, basket_1)
  intended: pick(butter_1) [timeout=20s] -> place(butter_1, basket_1)
- id: val-onfail-string
  kind: value
  scene: soup_tomato
  reply: pick(milk_1) [on_fail="skip"] -> place(milk_1, basket_1)
  intended: pick(milk_1) [on_fail=skip] -> place(milk_1, basket_1)
- id: val-choice-case
  kind: value
  scene: mug_pudding
  reply: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=Right_Of)
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: val-choice-words
  kind: value
  scene: mug_pudding
  reply: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation="right of")
  intended: pick(chocolate_pudding_1) -> place(chocolate_pudding_1, plate_1, relation=right_of)
- id: val-budget-words
  kind: value
  scene: soup_cheese
  reply: 'budget(attempts=twenty, time=120)

    pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)'
  intended: 'budget(attempts=20, time=120s)

    pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)'
- id: mix-numbered-alias-quoted
  kind: mixed
  scene: kitchen_org
  reply: '1. grab(''black_bowl_1'')

    2. put(''black_bowl_1'', ''plate_1'')

    3. shut(''bottom_drawer'') [retries=5,]'
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) -> close(bottom_drawer) [retries=5]
- id: mix-json-alias-words
  kind: mixed
  scene: soup_cheese
  reply: '[{"skill": "GRAB", "args": ["soup"]}, {"skill": "put", "args": ["soup", "basket"], "retries": "three"}]'
  intended: pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1) [retries=3]
- id: mix-missing-pick
  kind: mixed
  scene: stove_moka
  reply: turn_on(stove_1); place(moka_pot_1, stove_1)
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: mix-misspelt
  kind: mixed
  scene: soup_tomato
  reply: '1. pikc(tomato_sauce_1)

    2. plcae(tomato_sauce_1, basket_1)'
  intended: pick(tomato_sauce_1) -> place(tomato_sauce_1, basket_1)
- id: mix-mention-then-plan
  kind: mixed
  scene: cheese_butter
  reply: 'I should not call place(butter_1, basket_1) before picking it. So the plan is:


    pick(butter_1) -> place(butter_1, basket_1) -> pick(milk_1) -> place(milk_1, basket_1)'
  intended: pick(butter_1) -> place(butter_1, basket_1) -> pick(milk_1) -> place(milk_1, basket_1)
- id: mix-group-semicolon
  kind: mixed
  scene: kitchen_org
  reply: '{ pick(black_bowl_1) -> place(black_bowl_1, plate_1) } [retries=2]; close(bottom_drawer)'
  intended: '{ pick(black_bowl_1) -> place(black_bowl_1, plate_1) } [retries=2] -> close(bottom_drawer)'
- id: mix-goal-label
  kind: mixed
  scene: stove_moka
  reply: 'Goal: turned_on(stove_1)

    Plan:

    turn_on(stove_1)'
  intended: 'goal turned_on(stove_1)

    turn_on(stove_1)'
- id: mix-step-kw-time
  kind: mixed
  scene: two_mugs
  reply: 'Step 1: PICK(obj=''white_mug_1'')

    Step 2: PLACE(obj=''white_mug_1'', target=''left plate'') [timeout=15]'
  intended: pick(white_mug_1) -> place(white_mug_1, plate_1) [timeout=15s]
- id: mix-ambiguous-left
  kind: mixed
  scene: kitchen_org
  reply: pick(bowl) -> place(bowl, plate_1)
  intended: null
- id: mix-alternatives-arrow
  kind: mixed
  scene: kitchen_org
  reply: pick(black_bowl_1) => place(black_bowl_1, plate_1) | place(black_bowl_1, plate_2)
  intended: pick(black_bowl_1) -> place(black_bowl_1, plate_1) | place(black_bowl_1, plate_2)
- id: md-bold-backticks
  kind: separator
  scene: soup_cheese
  reply: 'Sure! Here''s the plan:


    **Step 1:** `pick(alphabet_soup_1)`

    **Step 2:** `place(alphabet_soup_1, basket_1)`


    This puts the soup in the basket.'
  intended: pick(alphabet_soup_1) -> place(alphabet_soup_1, basket_1)
- id: md-bullets-explained
  kind: separator
  scene: soup_cheese
  reply: '- `pick(cream_cheese)`: grab the cheese

    - `place(cream_cheese, basket)`: drop it'
  intended: pick(cream_cheese_1) -> place(cream_cheese_1, basket_1)
- id: list-prose-arrow
  kind: separator
  scene: stove_moka
  reply: 'Action sequence:

    1. Turn on the stove -> turn_on(stove_1)

    2. Pick up the moka pot -> pick(moka_pot_1)

    3. Place it -> place(moka_pot_1, stove_1)'
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
- id: json-object-target
  kind: json
  scene: stove_moka
  reply: '{"plan": [{"skill": "turn_on", "object": "stove_1"}, {"skill": "pick", "object": "moka_pot_1"}, {"skill": "place", "object": "moka_pot_1", "target": "stove_1"}]}'
  intended: turn_on(stove_1) -> pick(moka_pot_1) -> place(moka_pot_1, stove_1)
