"""Test-suite settings shared by every test file.

Hypothesis runs derandomized by default, so a CI run explores the same examples as the last
local run and a red build always reproduces. `pytest --hypothesis-profile=explore` draws
fresh random examples (and more of them) to hunt for new failures locally.
"""

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("explore", max_examples=500, print_blob=True)
settings.load_profile("ci")
