"""The project's proof suite that CI runs, and its reports (see verification/mutation.py)."""
