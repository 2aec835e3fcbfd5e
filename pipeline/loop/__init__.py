"""The model-versus-measurement loop: compare, diagnose (which effect is
missing), improve (add it and refit)."""
