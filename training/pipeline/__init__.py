"""The whole pipeline as one command (``build``): every stage of both sexes, in order."""
