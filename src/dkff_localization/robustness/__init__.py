"""Robustness tooling: process sampling (/proc), the soak recorder and the load generator (docs/ROBUSTNESS.md)."""
