"""The benchmark of issue 5: cost per cycle, rule generation, replay speed, live loop."""
