"""The data stage: anny's population, the layered subjects and their transfer, the measurements,
the training data drawn from them, and the data report."""
