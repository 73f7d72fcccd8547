"""monkey-render: headless OpenGL renderer of the Monkey Solar System coursework scene."""

__version__ = "0.1.0"
