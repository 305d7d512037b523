"""The trial runner: one trial, and suites of them across workers."""
