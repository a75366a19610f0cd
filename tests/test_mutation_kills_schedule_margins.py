"""Tests written to kill surviving mutants of ``flexlv.autopilot.schedule``'s margin schedule (issue 16, docs/mutation.md).

``MarginSchedule``, ``margin_schedule``, ``first_failure`` and ``MarginFailure``; the scheduled autopilot's own
survivors are in ``tests/test_mutation_kills_schedule.py``.
"""
