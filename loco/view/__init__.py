"""Replays of runs in a web browser and campaign reports as a web page.

A run folder written with ``--out`` (``log.npz``, ``events.jsonl``, ``summary.json``)
becomes a replay (:mod:`loco.view.record`): the scene's geometry from the simulator's
MuJoCo model, the robot's geom poses per frame, the disturbances, the primitive timeline,
each primitive's S margin and the plan requests. :mod:`loco.view.server` serves it with a
self-contained page (hand-written WebGL and 2D canvas, no third-party script), so it works
offline and on a headless machine through a forwarded port. :mod:`loco.view.report_html`
writes a campaign's ``report.html``.
"""
