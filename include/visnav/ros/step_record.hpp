#pragma once
// runtime::StepRecord -> ros1::StepView (see step_view.hpp), and the annotated view of a step.
#include <opencv2/core.hpp>
#include <vector>

#include "visnav/ros/step_view.hpp"
#include "visnav/runtime/runner.hpp"

namespace visnav::ros1 {

/// The record's values; the view keeps the record's frame pointer (valid during its callback).
StepView step_view(const runtime::StepRecord& rec);

}  // namespace visnav::ros1
