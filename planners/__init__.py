"""Pure-numerics gait planners (numpy/scipy only; never imports biped_pin)."""
