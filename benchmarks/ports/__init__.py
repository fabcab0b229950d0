"""Peer implementations of the scene specification (docs/scene.md), written as a competent user of each tool would."""
