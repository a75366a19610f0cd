"""Tests written to kill surviving mutants of ``flexlv.flight.responses``' figures and frozen pitch plants (issue 16).

``TimeVaryingClosedLoop.plot``, ``TimeVaryingFlightResponse.plot`` and ``frozen_pitch_plants``; the other
survivors of the module are in ``tests/test_mutation_kills_flight_responses.py`` (docs/mutation.md).
"""
