"""The model stage: the TailorMe mesh autoencoder (mesh hierarchy ``hierarchy``, SpiralNet++
layers ``spiral``, ``network``), its losses and training loop (``train``), and the fits made
on a trained model that the browser's scan fit starts from (``skin_encoder``, ``start_step``,
``edit_directions``).

A sample X is (vertices, 3) in meters: the skin (13,348 rows) then the wrap outside region E;
each component has its own decimation levels, pooling operators and spiral sequences.
"""
