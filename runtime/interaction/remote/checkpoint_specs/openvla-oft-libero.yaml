name: openvla-oft-libero
description: >-
  OpenVLA-OFT fine-tuned on LIBERO (2 images, 8-D proprio, chunk 8 run open loop), served by
  vla-scripts/deploy.py, fed as experiments/robot/libero/run_libero_eval.py feeds it: the
  third-person (agentview) image as full_image and the wrist image, upright uint8 (the server resizes
  them to 224x224); the raw 8-D state (end-effector position in LIBERO's world frame, axis-angle,
  finger joints; the server normalises it); the skill's instruction. Actions are normalised OSC_POSE
  deltas (one unit = 0.05 m or 0.5 rad, converted to metres and radians) with the RLDS gripper
  (0 = close, 1 = open) mapped to [-1, 1], binarised and flipped. A LiLo-style fine-tune would put
  the object-frame pieces (ee_*_obj) in the state instead. Conventions and their upstream sources:
  runtime/interaction/remote/checkpoints.py.
protocols: [openvla-oft]
stats_key: libero_spatial_no_noops
observation:
  images:
    - {key: full_image, source: extras.agentview_rgb}
    - {key: wrist_image, source: wrist_rgb}
  state_key: state
  state_layout: [ee_pos_world_m, ee_axisangle_world_rad, gripper_qpos_m]
  state_dtype: float64
  state_origin_m: [-0.66, 0.0, 0.912]
  instruction_key: instruction
actions:
  horizon: 8
  dim: 7
  execute: 8
  # RLDS gripper 0 = close, 1 = open -> [-1, 1] -> binarised -> flipped to -1 = open, +1 = close.
  postprocess: [gripper_01_to_pm1, gripper_sign, gripper_invert, libero_osc_to_si]
