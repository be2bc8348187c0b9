"""Evaluation of a trained model on the test split (``python -m training evaluate``)."""
