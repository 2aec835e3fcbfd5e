"""What a study is, in the user's units: the study file, microparameters,
calibration knobs, measurement files, points and quantities. Imports nothing
else of the pipeline."""
