#pragma once
// visnav.Simulation, run(controller=...), sweep, dataset and servo_features (simulation.cpp).
#include <pybind11/pybind11.h>

namespace visnav::python {

void bind_simulation(pybind11::module_& m);

}  // namespace visnav::python
