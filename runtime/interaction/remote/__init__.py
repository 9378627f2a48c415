"""Clients and loopback servers for remote skill policies (OpenVLA-OFT over HTTP, openpi over websocket).

The clients implement :class:`runtime.interaction.policy.SkillPolicy`; what each checkpoint expects on the
wire (keys, image handling, state layout, action shape and post-processing) is data in ``checkpoint_specs/``.
"""
