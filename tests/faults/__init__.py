"""Bad inputs and faults: each case asserts the exact outcome (issue 22).

Every case feeds placebench one mistake or fault and asserts what a researcher should see: the
exit status, a message naming the culprit (file, key or value) and what is valid, no Python
traceback, and no trial rows where the mistake was to be caught before the first trial (or the
rows and the summary intact where it happens during a run).
"""
