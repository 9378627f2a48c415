"""The Interaction Module: observations for skill policies (masked wrist image, object-frame
proprioception), the skill-policy protocol, the embedded scripted policy, the skill runner, and
(``remote``) clients for policy servers.

Entry points: :func:`runtime.interaction.runner.run_skill`,
:func:`runtime.interaction.embedded.embedded_policy`, :class:`runtime.interaction.policy.SkillPolicy`.
"""
