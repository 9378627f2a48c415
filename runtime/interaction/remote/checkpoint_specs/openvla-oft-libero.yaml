name: openvla-oft-libero
description: >-
  OpenVLA-OFT fine-tuned on LIBERO (2 images, 8-D proprio, chunk 8 run open loop), served by
  vla-scripts/deploy.py. The state is the robot's own proprio as the stock checkpoints were trained on
  (end-effector position, axis-angle, finger joints in lilo's world frame); a LiLo-style fine-tune
  would put the object-frame pieces (ee_*_obj) there instead. Images travel at full size (the server
  resizes); lilo's renders are upright, which is what LIBERO's 180-degree flip of its raw frames gives.
protocols: [openvla-oft]
stats_key: libero_spatial_no_noops
observation:
  images:
    - {key: full_image, source: extras.agentview_rgb}
    - {key: wrist_image, source: wrist_rgb}
  state_key: state
  state_layout: [ee_pos_world_m, ee_axisangle_world_rad, gripper_qpos_m]
  state_dtype: float64
  instruction_key: instruction
actions:
  horizon: 8
  dim: 7
  execute: 8
  # RLDS gripper 0 = close, 1 = open -> [-1, 1] -> binarised -> flipped to -1 = open, +1 = close.
  postprocess: [gripper_01_to_pm1, gripper_sign, gripper_invert]
