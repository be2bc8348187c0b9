"""Benchmarks on bodies the model was not trained on: a shifted population, scanned as a clinic
delivers it, fitted by the browser's own algorithm over the bundle's ONNX graphs."""
