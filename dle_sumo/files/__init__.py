"""Files this package writes: atomically, so a kill never leaves a torn one."""
