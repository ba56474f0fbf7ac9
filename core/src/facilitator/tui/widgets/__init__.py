"""Widgets of the teaching app: the room, the behavior palette, activity panels, Table I."""
