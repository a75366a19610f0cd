"""Mutation kill tests for flexlv.loads (part: history); see docs/mutation/loads.md.

Filled in by the mutation triage; each test names the mutants it kills and what it checks against.
"""
