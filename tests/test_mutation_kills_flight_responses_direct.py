"""Mutation kill tests for flexlv.flight.responses (part: direct); see docs/mutation/flight_responses.md.

Filled in by the mutation triage; each test names the mutants it kills and what it checks against.
"""
