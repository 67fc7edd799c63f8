"""The shipped MJCF models (package data: ``importlib.resources.files("mjcf")``)."""
