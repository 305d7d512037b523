"""Plug-ins defined outside placebench, for tests."""
