"""Front ends: the command line and `reproduce` (argument parsing and reports only;
the work is the library's)."""
