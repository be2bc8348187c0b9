"""Export of a trained model to the browser's asset bundle (public/models/<sex>/)."""
