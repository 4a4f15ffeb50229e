"""DVC stages: one thin Typer command each (`python -m stages.<name>`); logic lives in lib/."""
