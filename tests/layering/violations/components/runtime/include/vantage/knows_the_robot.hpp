#pragma once
// A framework header that includes a robot module: check_layers.cmake must reject it.
#include <vantage/mapping/angle_grid.hpp>
