"""The study machinery that ``reproduce`` (the paper's study) and ``scale`` (the scaling
study) share: the policy registry (``policies``), the frozen ``Job`` record (``jobs``),
the plans (``plan``, ``scale_plan``), one job's training and tests (``runs``), where jobs
run (``executors``, ``execute``), the tables (``table``, ``scale_table``) and the figures
(``figures``)."""
