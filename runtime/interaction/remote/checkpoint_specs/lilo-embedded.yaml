name: lilo-embedded
description: >-
  lilo's own skill policies (embedded or learned) as `lilo serve` offers them over either wire format: the masked
  wrist image, the end-effector pose in the object's frame flattened row-major into the state slot with
  the gripper opening (the LiLo paper's object-centric proprio), the robot's own pose whole, the
  instruction, and the skill's name, object category and extras. Chunks of up to 16 steps are executed
  whole; an empty chunk means done.
protocols: [openpi, openvla-oft]
observation:
  images:
    - {key: observation/wrist_image, source: wrist_rgb}
  state_key: observation/state
  state_layout: [T_obj_ee_flat16, gripper_m]
  state_dtype: float64
  instruction_key: prompt
  skill_key: lilo/skill
  category_key: lilo/category
  world_pose_key: lilo/T_world_ee
  extras_key: lilo/extras
  reset_key: lilo/reset
actions:
  horizon: 16
  dim: 7
  execute: 16
  variable_horizon: true
  postprocess: []
