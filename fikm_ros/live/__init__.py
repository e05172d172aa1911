"""Running the executables together: processes on a private DDS domain, and a monitor."""
