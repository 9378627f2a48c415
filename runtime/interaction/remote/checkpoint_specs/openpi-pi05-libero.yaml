name: openpi-pi05-libero
description: >-
  openpi pi05_libero as scripts/serve_policy.py serves it, fed as openpi's examples/libero/main.py
  feeds it: the third-person (agentview) and wrist images upright, resized with padding to 224x224
  uint8; the 8-D state (end-effector position in LIBERO's world frame, axis-angle, finger joints);
  the skill's instruction as the prompt. Actions are normalised OSC_POSE deltas (one unit = 0.05 m or
  0.5 rad, converted to metres and radians) with LIBERO's -1 = open, +1 = close gripper; 5 of each
  10-step chunk are executed before asking again. Conventions and their upstream sources:
  runtime/interaction/remote/checkpoints.py.
protocols: [openpi]
stats_key: pi05_libero
observation:
  images:
    - {key: observation/image, source: extras.agentview_rgb, resize_with_pad: [224, 224]}
    - {key: observation/wrist_image, source: wrist_rgb, resize_with_pad: [224, 224]}
  state_key: observation/state
  state_layout: [ee_pos_world_m, ee_axisangle_world_rad, gripper_qpos_m]
  state_dtype: float64
  state_origin_m: [-0.66, 0.0, 0.912]
  instruction_key: prompt
actions:
  horizon: 10
  dim: 7
  execute: 5
  postprocess: [libero_osc_to_si]
