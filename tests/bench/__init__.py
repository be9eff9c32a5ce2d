"""Tests of granpde.bench: the hard-case stability suite and the report machinery."""
