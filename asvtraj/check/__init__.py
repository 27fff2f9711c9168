"""The independent checks of a planned trajectory (forward simulation, dense clearances, the
contract's metrics, hull to hull against other vessels) and the figures of whether a boat
should sail it.

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "verify": ["Verification", "verify"],
    "quality": ["Quality", "quality"],
    "traffic": ["TrafficCheck", "check_traffic"],
})
