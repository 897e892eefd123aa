"""For the range tests: how a message states a range. Only a field's declared range may
say so of a value (tactile_drake/ranges.py); a rule joining fields words it otherwise."""
import re

RANGE_WORDS = re.compile(r"must be (>|<|within|a number|an integer|one of|a list|\d+ finite)")
