"""Tests written to kill surviving mutants of ``flexlv.aeroelastic`` along the flight (issue 16, docs/mutation.md).

``AeroelasticPlant`` (``to_json``, ``mode_poles``, ``nodal_alpha``, ``unstable_poles``), ``aeroelastic_pitch_plant``,
``pitch_coefficients_along_flight``, ``_flight_point`` and ``CoefficientsAlongFlight``; the survivors of
``aeroelastic_plant``, ``aero_matrices``, ``nodal_normal_forces`` and ``_sensor`` are in
``tests/test_mutation_kills_aeroelastic.py``.
"""
