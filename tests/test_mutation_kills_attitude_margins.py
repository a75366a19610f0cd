"""Tests written to kill surviving mutants of ``flexlv.autopilot.margins`` (issue 16, docs/mutation.md)."""
