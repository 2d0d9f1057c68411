"""Model validation and analysis: generic tools usable on any logs (`diagnose`)."""
