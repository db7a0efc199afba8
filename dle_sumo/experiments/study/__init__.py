"""The paper's study, in three parts: the plan (which runs, with which settings), the
runs (train, test, record one), and the table (APR, crashes, safety checks, markdown).
``experiments/reproduce.py`` runs the plan and writes the table."""
