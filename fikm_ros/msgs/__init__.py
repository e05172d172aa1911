"""Messages: the recorded types as plain objects, their CDR, and conversion to the core."""
