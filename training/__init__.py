"""TailorMe training package: builds the layered body data, the model and the browser bundle.

Stages, each importing only the ones below it (pyproject.toml's import-linter contract):
``cli`` (the commands) → ``pipeline`` (``build``: every stage of both sexes) → ``export`` (the
only writer of public/models/) and ``evaluation`` (the model reports), side by side → ``model``
(network, training, the fits on a trained model) → ``data`` (population, layered subjects,
measurements, training data, data report) → ``anatomy`` (skeleton, wrap) → ``geometry``.

Frames and units everywhere: anny's rest pose (A-pose), meters, z up, x toward the body's
left, -y toward the front. Vertex arrays are float64 (V, 3) inside Python.
"""
