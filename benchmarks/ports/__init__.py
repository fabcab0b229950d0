"""Peer implementations of SPEC, written as a competent user of each tool would."""
