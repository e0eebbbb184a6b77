"""Command line: ``shallowsph run`` runs the built-in default scene (placeholder until CLI)."""


def main(argv=None):
    from .experiments import main as run_main

    return run_main(argv)
