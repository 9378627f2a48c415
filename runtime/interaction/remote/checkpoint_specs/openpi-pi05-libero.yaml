name: openpi-pi05-libero
description: >-
  openpi pi05_libero (action_horizon 10, sliced to 7-D by the output transforms), served by
  scripts/serve_policy.py. The state is the robot's own proprio, as for OpenVLA-OFT's LIBERO
  checkpoints. Images are resized with padding to 224x224 on the client; actions already use LIBERO's
  -1 = open, +1 = close and pass through. The LIBERO example replans every 5 steps.
protocols: [openpi]
stats_key: pi05_libero
observation:
  images:
    - {key: observation/image, source: extras.agentview_rgb, resize_with_pad: [224, 224]}
    - {key: observation/wrist_image, source: wrist_rgb, resize_with_pad: [224, 224]}
  state_key: observation/state
  state_layout: [ee_pos_world_m, ee_axisangle_world_rad, gripper_qpos_m]
  state_dtype: float64
  instruction_key: prompt
actions:
  horizon: 10
  dim: 7
  execute: 5
  postprocess: []
