"""Study texts and hostile strings shared by the report tests."""

from __future__ import annotations

SMALL_REAL = """
[study]
name = "small real"
terrains = ["terrains/paper-*.geojson"]
actions = [3, 6, 9]
runs = 4
cycles = 300
evaluators = ["qlearning", "tripod", "optimal"]
seed = 1
"""

#: Strings that would run script or break the markup if they reached the page unescaped.
HOSTILE_ID = '<script>alert("id")</script>'
HOSTILE_NAME = "<img src=x onerror=alert(1)>"  # the terrain's file stem: no "/" allowed
HOSTILE_STUDY = '</title><script>alert("study")</script>'
