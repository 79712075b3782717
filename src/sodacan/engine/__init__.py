"""Integration: compiled right-hand sides, variational equations, events, tolerances."""
