"""TailorMe training package: builds the layered body data, the model and the browser bundle.

Frames and units everywhere: anny's rest pose (A-pose), meters, z up, x toward the body's
left, -y toward the front. Vertex arrays are float64 (V, 3) inside Python.
"""
