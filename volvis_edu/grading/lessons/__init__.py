"""One module per lesson declaring its exercises (``lesson00.py`` for lesson 00, ...)."""
