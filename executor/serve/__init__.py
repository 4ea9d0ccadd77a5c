"""The script server (thesis 6.2): `bimanual serve`, its HTTP API and its command page."""
