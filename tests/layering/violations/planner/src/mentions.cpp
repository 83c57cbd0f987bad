// The planner names the perception module here: check_layers.cmake must reject it.
