"""What a run starts from: the scene, as config and as initial particles.

`schema`: every key, its default and check; `bounds`: bounded YAML (sizes, depth, anchors);
`config`: YAML -> dict -> --set overrides -> frozen dataclasses; `registry`: the scenes by name
and what they derive (lambda, h, the exact star); `load`: a shipped scene by name, or a scene
back from a snapshot's parameters; `resolution`: kernel.neighbours, the resolution rule;
`toy_star`, `collision`, `shock_tube`: the initial conditions. A scene that needs a relaxation
run first is handed the means to run it (`relax`) by `sphsim.run`; it never imports the run loop.

May import: `sphsim.io` (a relaxed star read back), `sphsim.engine` (particles, the effect and
kernel registries), `sphsim.analysis`, `sphsim.errors`.
"""
