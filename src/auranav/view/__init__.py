"""The live web view of a fleet (``auranav view``, ``auranav run --view``)."""
