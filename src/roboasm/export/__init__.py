"""What a run turns into outside roboasm: reports, pictures and the real cell's robot programs.

Import the module you need (``roboasm.export.urscript``, ``roboasm.export.send``, ...): this package
re-exports nothing, so importing one exporter never pulls in another's dependencies.
"""

__all__: list[str] = []
