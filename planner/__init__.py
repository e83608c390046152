"""smplan: design simple machines (levers, stairs, ramps, bridges) from found objects."""
__version__ = "0.1.0"
