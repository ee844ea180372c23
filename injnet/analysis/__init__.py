"""Analyses on results: what injector engineers read off a run."""
