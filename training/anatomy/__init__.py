"""Anatomical layers built on the template body."""
