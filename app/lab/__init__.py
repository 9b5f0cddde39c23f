"""The lab framework: what a lab page declares and how it runs.

`app.lab.spec` is the declaration a module in ``labs/`` writes (parameters with
the lecture's symbols, signals, plots, panels, scene nodes, presets, text);
`app.lab.runtime` turns it into a running lab (kinematic, time-stepped
kinematic, or a MuJoCo plant in the loop), `app.lab.recorder` keeps its
history and `app.lab.scene` draws an arm from its DH table. It sits between
the simulation (`app.sim`) and the Session API (`app.session`); it knows
nothing of the web.
"""
