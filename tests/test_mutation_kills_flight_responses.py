"""Tests written to kill surviving mutants of ``flexlv.flight.responses`` (issue 16, docs/mutation.md).

The results' ``to_json``, the jettison mapping and the small helpers; the figures' and ``frozen_pitch_plants``'
survivors are in ``tests/test_mutation_kills_flight_responses_plots.py``.
"""
