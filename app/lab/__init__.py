"""The lab framework: what a lab page declares and how it runs.

`app.lab.spec` is the declaration a module in ``labs/`` writes (parameters with
the lecture's symbols and routes, signals, plots, panels, scene nodes, presets,
tasks, text), sized for the robot in use by `app.lab.shape`; `app.lab.runtime`
turns it into a running lab: `KinematicRuntime`, `app.lab.timed`'s
time-stepped kinematic runtime, or `app.lab.sim_runtime`'s plant in the loop
built from a lab's small builders (`app.lab.flexible_runtime` and
`app.lab.flexible_scene` for the flexible joint, `app.lab.shadow` for a comparison
loop run in step, `app.lab.model_based` for the reference-model sliders and the
joint-space line, `app.lab.planning_runtime` for the path planner and its plant run,
with `app.lab.planning` its products; `app.lab.ik_runtime`, `app.lab.ik_params` and
`app.lab.ik_scene` for inverse kinematics). `app.lab.background` computes heavy work
(a planner) in a child process, off the loop and off the session's lock.
`app.lab.recorder` keeps the history of the whole run, `app.lab.scene`,
`app.lab.ghosts` and `app.lab.paths` draw arms, arrows, ghosts and TCP trails,
`app.lab.arm_params`, `app.lab.target` (a pose and its draggable gizmo) and
`app.lab.charts` are the sliders and plots several labs declare alike. It sits
between the simulation (`app.sim`) and the Session API (`app.session`); it
knows nothing of the web.
"""
