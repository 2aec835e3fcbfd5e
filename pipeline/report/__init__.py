"""Figures, tables and reports written from results: a study's, a
diagnosis's and a proof's. Nothing here computes a model."""
