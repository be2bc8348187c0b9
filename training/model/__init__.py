"""The TailorMe mesh autoencoder: mesh hierarchy (``hierarchy``) and SpiralNet++ layers (``spiral``).

A sample X is (vertices, 3) in meters: the skin (13,348 rows) then the wrap outside region E;
each component has its own decimation levels, pooling operators and spiral sequences.
"""
