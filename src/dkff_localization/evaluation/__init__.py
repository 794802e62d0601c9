"""Evaluation of a pose estimate against ground truth: metrics, plots, bag/CSV input (issue 6)."""
