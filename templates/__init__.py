"""Deck templates (Jinja2): one partial per physical component, one file per scene."""
